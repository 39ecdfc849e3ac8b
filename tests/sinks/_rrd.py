"""Reading .rrd files back through rerun's own RrdReader (tests)."""
from __future__ import annotations


def read_rrd(path):
    """{entity: [record batches]} of an .rrd file."""
    from rerun.chunk import RrdReader

    out: dict[str, list] = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        out.setdefault(str(chunk.entity_path), []).append(chunk.to_record_batch())
    return out


def column(batches, name):
    """All rows of a column, concatenated across chunks, as Python objects."""
    rows = []
    for b in batches:
        if name in b.schema.names:
            rows.extend(b.column(name).to_pylist())
    return rows


def sim_times(batches):
    """The sim_time column in s."""
    return [t.total_seconds() if hasattr(t, "total_seconds") else t / 1e9 for t in column(batches, "sim_time")]

"""Cut an .rrd recording back to a simulated time (``mpsframe resume``).

A run killed after its last checkpoint recorded frames past it; the continuation
records them again into ``run.seg<k>.rrd``.  :func:`cut_rrd_after` drops, from the
earlier file, every row on the ``sim_time`` timeline after the time the run resumed
from, as the CSV series and the MCAP recording are cut.  Static data (the config, the
measured references) is kept.  A file cut short by the kill first loses its torn last
message: an .rrd is a 12-byte file header and then messages, each a
little-endian ``(kind: u64, length: u64)`` header and its payload; kind 0 ends the
stream (rerun-sdk 0.41, pinned in pyproject.toml).
"""
from __future__ import annotations

import os
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

FILE_HEADER_BYTES = 12
RRD_MAGIC = b"RRF2"
_MESSAGE_HEADER = struct.Struct("<QQ")
_END = 0
_KNOWN_KINDS = (1, 2, 3)  # store info, arrow data, blueprint activation
TIMELINE = "sim_time"


@dataclass(frozen=True)
class RrdCut:
    """What :func:`cut_rrd_after` did to one recording."""

    path: Path
    t: float  # s, the simulated time kept up to
    kept_rows: int  # rows on the sim_time timeline
    dropped_rows: int  # rows logged after t
    was_complete: bool  # the file had its end marker (False: a killed writer's file)
    rewritten: bool

    def describe(self) -> str:
        state = "" if self.was_complete else " (a kill tore it: read up to its last whole message)"
        return (f"{self.path.name} cut back to t = {self.t:.6g} s, where this run resumed: "
                f"{self.dropped_rows} rows recorded after it dropped, {self.kept_rows} kept{state}")


def whole_messages(fh: BinaryIO) -> tuple[int, bool]:
    """The length in bytes of the whole messages at the start of the .rrd open as ``fh``
    (read by their headers, not loaded), and whether they end with the end-of-stream
    message.  ValueError if it is no .rrd or holds a message of a kind it does not know."""
    fh.seek(0, os.SEEK_END)
    size = fh.tell()
    fh.seek(0)
    if size < FILE_HEADER_BYTES or fh.read(len(RRD_MAGIC)) != RRD_MAGIC:
        raise ValueError("not an .rrd file (it does not start with the RRF2 magic bytes)")
    off = FILE_HEADER_BYTES
    while off + _MESSAGE_HEADER.size <= size:
        fh.seek(off)
        kind, length = _MESSAGE_HEADER.unpack(fh.read(_MESSAGE_HEADER.size))
        if kind == _END:
            return off, True
        if kind not in _KNOWN_KINDS:
            raise ValueError(f"not a readable .rrd: a message of unknown kind {kind} at byte {off}")
        end = off + _MESSAGE_HEADER.size + length
        if end > size:  # torn: the writer was killed while it wrote this one
            break
        off = end
    return off, False


def cut_rrd_after(path: Path, t: float, *, application_id: str, recording_id: str, eps_s: float = 1e-9) -> RrdCut:
    """Rewrite ``path`` without the rows on ``sim_time`` after ``t`` (s).  A complete file
    with nothing after ``t`` is read once and left untouched; a torn one (killed writer)
    first loses its torn last message, which no reader can read, and is then rewritten
    with its footer.  The new file replaces the old in one step.  ``application_id`` /
    ``recording_id`` are used where the file does not say its own."""
    import pyarrow as pa
    import rerun.chunk as rc

    path = Path(path)
    with open(path, "rb") as fh:
        length, complete = whole_messages(fh)
    if not complete and length < path.stat().st_size:
        os.truncate(path, length)
    limit_ns = int(round((t + eps_s) * 1e9))

    def times(chunk):
        if chunk.is_static or TIMELINE not in chunk.timeline_names:
            return None
        return chunk.to_record_batch().column(TIMELINE).cast(pa.int64()).to_numpy(zero_copy_only=False)

    def keep(chunk):
        ts = times(chunk)
        if ts is None or (ts <= limit_ns).all():
            return [chunk]
        mask = ts <= limit_ns
        if not mask.any():
            return []
        return rc.Chunk.from_record_batch(chunk.to_record_batch().filter(pa.array(mask)))  # row and chunk ids kept

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "no footer/manifest": a killed writer's file
        reader = rc.RrdReader(str(path))
        stores = reader.recordings()
        kept = dropped = 0
        for chunk in reader.stream():  # one pass to count, holding a chunk at a time
            ts = times(chunk)
            if ts is not None:
                kept += int((ts <= limit_ns).sum())
                dropped += int((ts > limit_ns).sum())
        if complete and dropped == 0:
            return RrdCut(path, t, kept, 0, True, False)
        if stores:
            application_id, recording_id = stores[0].application_id, stores[0].recording_id
        tmp = path.with_name(path.name + ".tmp")
        try:
            reader.stream().flat_map(keep).write_rrd(str(tmp), application_id=application_id,
                                                     recording_id=recording_id)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    return RrdCut(path, t, kept, dropped, complete, True)


__all__ = ["RrdCut", "cut_rrd_after", "whole_messages"]

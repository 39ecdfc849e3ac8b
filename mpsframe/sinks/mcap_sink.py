"""``mcap`` sink: the ROS 2 topics of the ``ros2`` sink, recorded to ``<run_dir>/run.mcap``.

The same topics as the ``ros2`` sink with the same parameters, gauge velocities
(``gauge_velocity``), discharges (``discharge``), pressures (``pressures``) and inflows (``inflows``) included.

Profile ``ros2``, schema encoding ``ros2msg``, message encoding ``cdr`` (the layout of
rosbag2's MCAP plugin, which Foxglove reads), written with ``mcap_ros2`` from the
embedded ``.msg`` texts, so no ROS install is needed.  ``log_time`` and
``publish_time`` are the simulated time in ns by default (``log_time: wall`` for the
wall clock), so ``replay`` at rate 1 plays the flow in physical time.

Crash safety: messages go into chunks of ``chunk_size_mb``; a chunk is written and the
file flushed as soon as it fills, or after ``flush_every_wall_s`` of wall time, so a
killed run leaves a file whose complete chunks a linear reader still decodes
(:func:`iter_messages` does that; ``mcap``'s own ``NonSeekingReader`` reads the same
and ends with ``EndOfFile`` at the cut).  Header, schemas-to-be, the resolved config
and the run info are written first; the run summary arrives at ``close``.

A continued run (``mpsframe resume``) records into ``run.seg<k>.mcap`` and first cuts
the earlier segments' files back to the simulated time it resumes from
(:func:`cut_after`), as the CSV series are: a run killed after its last checkpoint
recorded frames past it, which the continuation records again.  The cut file is
rewritten whole, with its index and an ``mpsframe.cut`` metadata record; a file with
nothing past that time is left as it is.  Recordings on the ``wall`` time base are cut
at their first ``/clock`` message past that time; without a clock they are left as they
are.

Metadata records: ``mpsframe.run`` (dim, particle counts, gauge names and positions,
section names, topics, time base, gauge references and, with ``gauge_velocity``,
velocity references as JSON), ``mpsframe.config`` (``json``: the resolved config) and
at close ``mpsframe.summary`` (``json``).  The same config and
summary are also attachments ``config.json`` / ``summary.json``.

Drop policy: never drops (``block``): a recording must be complete.
"""
from __future__ import annotations

import importlib.util
import json
import os
import re
import struct
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Iterator, Literal, Mapping, Sequence

import numpy as np
from pydantic import Field

from mpsframe.sinks import ros_messages as rm
from mpsframe.sinks.base import Frame, RunInfo, Sink, SinkUnavailable, cut_earlier_segments
from mpsframe.sinks.registry import SINKS

INSTALL_HINT = "install the recording extra: pip install -e '.[record]'"
MCAP_MAGIC = b"\x89MCAP0\r\n"


def require_mcap() -> None:
    for mod in ("mcap", "mcap_ros2"):
        if importlib.util.find_spec(mod) is None:
            raise SinkUnavailable(f"the '{mod}' package is not installed; {INSTALL_HINT}")


def to_json(obj: Any) -> str:
    """JSON of plain config data; numpy and paths become lists / strings."""

    def default(o: Any) -> Any:
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, Mapping):
            return dict(o)
        return str(o)

    return json.dumps(obj, default=default, sort_keys=True)


class McapParams(rm.TopicParams):
    """Keys of the ``mcap`` sink."""

    filename: str = Field("run.mcap", description="file name, relative to the run directory")
    chunk_size_mb: float = Field(4.0, gt=0, description="a chunk is written once it holds this much, MiB")
    compression: Literal["none", "lz4", "zstd"] = Field(
        "none", description="per-chunk compression (random floats gain <10%; zstd triples the cost)"
    )
    flush_every_wall_s: float | None = Field(
        5.0, gt=0, description="also close the open chunk after this wall time, s (null: only when full)"
    )
    fsync: bool = Field(False, description="fsync after each chunk (survives power loss, not only a kill)")
    log_time: Literal["sim", "wall"] = Field("sim", description="message log/publish time base")


@SINKS.register
class McapSink(Sink):
    """ROS 2 topics (gauges, PointCloud2, /clock, gauge velocities, discharges, inflows) recorded as CDR in an
    MCAP file."""

    name: ClassVar[str] = "mcap"
    Params: ClassVar[type] = McapParams
    wants: ClassVar[frozenset[str]] = frozenset({"x", "v", "p", "type", "gauges"})
    path_keys: ClassVar[tuple[str, ...]] = ("filename",)

    def __init__(self, params: McapParams):
        super().__init__(params)
        self.topics = rm.topic_names(params)
        self.path: Path | None = None
        self._writer = None
        self._f = None
        self.velocity_fields = params.velocity_fields()
        self.measured_fields = params.measured_fields()
        self.cut_notes: list[str] = []  # what open() did to the earlier segments' files
        self.counts: dict[str, int] = {"gauges": 0, "particles": 0, "clock": 0, **dict.fromkeys(self.measured_fields, 0)}

    @classmethod
    def check_available(cls) -> None:
        require_mcap()

    def fields_wanted(self) -> frozenset[str]:
        return self.wants | frozenset(self.measured_fields)

    def open(self, run: RunInfo) -> None:
        require_mcap()
        from mcap.exceptions import UnsupportedCompressionError
        from mcap.writer import CompressionType
        from mcap_ros2.writer import Writer

        p = self.params
        self.path = run.output_path(p.filename)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        comp = {"none": CompressionType.NONE, "lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD}[p.compression]
        self.cut_notes = cut_earlier_segments(run, p.filename, self.path, lambda path, t: cut_after(
            path, t, chunk_size=int(p.chunk_size_mb * 2**20), compression=comp, by_clock=p.log_time == "wall"))
        self._f = open(self.path, "wb")
        try:
            self._writer = Writer(self._f, chunk_size=int(p.chunk_size_mb * 2**20), compression=comp)
        except UnsupportedCompressionError as exc:
            self._f.close()
            raise SinkUnavailable(f"mcap compression '{p.compression}' needs a missing package ({exc})") from exc
        self._schemas = {k: self._writer.register_msgdef(k, text) for k, text in rm.MSGDEFS.items()}
        self._run = run
        self._gauge_names = tuple(run.gauge_names)
        self._cloud_due = rm.CloudSchedule(p.cloud_every_s)
        self._packer = rm.CloudPacker()
        now = time.time_ns()
        refs = {k: {"t_s": np.asarray(t).tolist(), "h_m": np.asarray(h).tolist()}
                for k, (t, h) in run.gauge_references.items()}
        velocity_refs = {k: {"t_s": np.asarray(t).tolist(), "uv_mps": np.asarray(uv).tolist()}
                         for k, (t, uv) in run.gauge_velocity_references.items()} if self.velocity_fields else {}
        self._writer.add_metadata("mpsframe.run", {
            "dim": str(run.dim),
            "n_particles": str(run.n_particles),
            "particle_counts": to_json(run.particle_counts),
            "gauge_names": to_json(list(run.gauge_names)),
            "gauge_positions": to_json([list(g) for g in run.gauge_positions]),
            "section_names": to_json(list(run.section_names)),
            "probe_names": to_json(list(run.probe_names)),
            "inflow_names": to_json(list(run.inflow_names)),
            "gauge_references": to_json(refs),
            "gauge_velocity_references": to_json(velocity_refs),
            "topics": to_json(self.topics),
            "time_base": p.log_time,
            "frame_id": p.frame_id,
        })
        config = to_json(run.config)
        self._writer.add_metadata("mpsframe.config", {"json": config})
        self._writer.add_attachment(now, 0, "config.json", "application/json", config.encode())
        self._f.flush()
        self._last_pos = self._f.tell()
        self._last_chunk_wall = time.monotonic()

    def notes(self) -> list[str]:
        return list(self.cut_notes)

    def _log_time(self, t: float) -> int:
        return rm.time_ns(t) if self.params.log_time == "sim" else time.time_ns()

    def _put(self, kind: str, schema: str, msg: dict, t: float) -> None:
        lt = self._log_time(t)
        self._writer.write_message(self.topics[kind], self._schemas[schema], msg,
                                   log_time=lt, publish_time=lt, sequence=self.counts[kind])
        self.counts[kind] += 1

    def write(self, frame: Frame) -> None:
        f, t, p = frame.fields, frame.t, self.params
        if p.clock:
            self._put("clock", rm.CLOCK, rm.clock_dict(t), t)
        if "gauges" in f and self._gauge_names:  # a scene without gauges records no gauge topic
            self._put("gauges", rm.FLOAT32_MULTI_ARRAY, rm.gauges_dict(f["gauges"], self._gauge_names), t)
        for name in self.measured_fields:
            if name in f:
                msg = rm.measured_dict(name, f[name], self._run)
                self._put(name, rm.FLOAT32_MULTI_ARRAY, msg, t)
        if "x" in f and self._cloud_due.due(t):
            c = rm.select(f, rm.type_mask(f["type"], p.cloud_types))
            data = self._packer.pack(c["x"], c["v"], c["p"], c["type"])
            self._put("particles", rm.POINTCLOUD2, rm.cloud_dict(t, p.frame_id, data, len(c["p"])), t)
        self._maybe_flush()

    def _maybe_flush(self) -> None:
        """Put a just-completed chunk on disk; close the open one when it is old."""
        p = self.params
        now = time.monotonic()
        inner = getattr(self._writer, "_writer", None)  # mcap.writer.Writer inside mcap_ros2's
        if p.flush_every_wall_s is not None and now - self._last_chunk_wall > p.flush_every_wall_s and inner:
            inner.flush()
        if self._f.tell() != self._last_pos:
            self._to_disk(now)

    def _to_disk(self, now: float) -> None:
        self._f.flush()
        if self.params.fsync:
            os.fsync(self._f.fileno())
        self._last_pos = self._f.tell()
        self._last_chunk_wall = now

    def flush(self) -> None:
        """Close the open chunk and put it on disk (fsync with ``fsync``)."""
        if self._writer is None:
            return
        inner = getattr(self._writer, "_writer", None)  # mcap.writer.Writer inside mcap_ros2's
        if inner is not None:
            inner.flush()
        self._to_disk(time.monotonic())

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._writer is None:
            return
        try:
            if summary is not None:
                text = to_json(summary)
                self._writer.add_metadata("mpsframe.summary", {"json": text})
                self._writer.add_attachment(time.time_ns(), 0, "summary.json", "application/json", text.encode())
            self._writer.finish()
        finally:
            self._writer = None
            self._f.close()

    def describe_outputs(self) -> list[str]:
        return [str(self.path)] if self.path else []


# -- reading back (replay, export, tests) ---------------------------------------------
class RecordingError(Exception):
    """A recording is missing, not an MCAP file, or unreadable; the message says which."""


@dataclass(frozen=True)
class Cut:
    """What :func:`cut_after` did to one recording."""

    path: Path
    t: float  # s, the simulated time kept up to
    kept: int  # messages
    dropped: int  # messages logged after t
    was_complete: bool  # the file had its summary (False: a killed writer's file)
    rewritten: bool

    def describe(self) -> str:
        state = "" if self.was_complete else " (it was cut short by a kill; now indexed)"
        return (f"{self.path.name} cut back to t = {self.t:.6g} s, where this run resumed: "
                f"{self.dropped} messages recorded after it dropped, {self.kept} kept{state}")


def _clock_ns(data: bytes) -> int:
    """The time a CDR-encoded rosgraph_msgs/Clock carries (ns): a 4-byte encapsulation
    header, then int32 sec and uint32 nanosec, in the byte order the header names."""
    order = "<" if data[1] & 1 else ">"
    sec, nanosec = struct.unpack_from(order + "iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def cut_after(path: Path, t: float, *, chunk_size: int = 4 * 2**20, compression=None, eps_ns: int = 1,
              by_clock: bool = False) -> Cut:
    """Rewrite the recording ``path`` without the messages logged after ``t`` (s, the
    ``sim`` time base), keeping its schemas, channels, metadata and attachments, and add
    an ``mpsframe.cut`` metadata record.  ``by_clock`` (the ``wall`` time base, whose log
    times are not simulated time): drop instead, in the order written, from the first
    ``/clock`` message past ``t`` on (the sink writes a frame's clock before its other
    messages); RecordingError if the file has no clock.  A complete file with nothing
    after ``t`` is left untouched; a truncated one (killed writer) is rewritten up to its
    last complete record, with an index.  The new file replaces the old in one step."""
    require_mcap()
    from mcap.exceptions import McapError
    from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader
    from mcap.writer import CompressionType, Writer

    path = check_recording(path)
    limit = rm.time_ns(t) + eps_ns
    with open(path, "rb") as fh:
        complete = _has_summary(fh)
        if complete and not by_clock:
            from mcap.reader import SeekingReader

            stats = SeekingReader(fh).get_summary().statistics
            fh.seek(0)
            if stats is not None and stats.message_end_time <= limit:
                return Cut(path, t, stats.message_count, 0, True, False)
        tmp = path.with_name(path.name + ".tmp")
        kept = dropped = 0
        try:
            with open(tmp, "wb") as out:
                writer = Writer(out, chunk_size=chunk_size,
                                compression=CompressionType.NONE if compression is None else compression)
                schemas: dict[int, int] = {}
                channels: dict[int, int] = {}
                schema_names: dict[int, str] = {}
                clock_channels: set[int] = set()
                started = past = False
                try:
                    for rec in StreamReader(fh).records:
                        if isinstance(rec, Header):
                            writer.start(rec.profile, rec.library)
                            started = True
                        elif isinstance(rec, Schema) and rec.id not in schemas:
                            schemas[rec.id] = writer.register_schema(rec.name, rec.encoding, rec.data)
                            schema_names[rec.id] = rec.name
                        elif isinstance(rec, Channel) and rec.id not in channels:
                            channels[rec.id] = writer.register_channel(rec.topic, rec.message_encoding,
                                                                       schemas.get(rec.schema_id, 0), dict(rec.metadata))
                            if schema_names.get(rec.schema_id) == rm.CLOCK and rec.message_encoding == "cdr":
                                clock_channels.add(rec.id)
                        elif isinstance(rec, Message):
                            if by_clock and rec.channel_id in clock_channels and _clock_ns(rec.data) > limit:
                                past = True
                            if (past if by_clock else rec.log_time > limit):
                                dropped += 1
                                continue
                            writer.add_message(channels[rec.channel_id], rec.log_time, rec.data, rec.publish_time,
                                               rec.sequence)
                            kept += 1
                        elif isinstance(rec, Metadata):
                            writer.add_metadata(rec.name, dict(rec.metadata))
                        elif isinstance(rec, Attachment):
                            writer.add_attachment(rec.create_time, rec.log_time, rec.name, rec.media_type, rec.data)
                except McapError:  # the torn record where a kill cut the file
                    pass
                if not started:
                    raise RecordingError(f"{path}: no MCAP header could be read; it was not cut back.")
                if by_clock and not clock_channels:
                    raise RecordingError(f"{path}: a recording on the wall-clock time base without /clock "
                                         "(clock: false) has no simulated time to cut by.")
                writer.add_metadata("mpsframe.cut", {"t_s": repr(float(t)), "dropped_messages": str(dropped),
                                                     "was_complete": str(complete).lower()})
                writer.finish()
            if complete and dropped == 0:
                tmp.unlink()
                return Cut(path, t, kept, 0, True, False)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    return Cut(path, t, kept, dropped, complete, True)


def check_recording(path: Path) -> Path:
    """``path`` as a Path, after checking it exists and starts with the MCAP magic."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such file.")
    if not path.is_file():
        raise RecordingError(f"{path}: not a file.")
    with open(path, "rb") as fh:
        head = fh.read(len(MCAP_MAGIC))
    if head != MCAP_MAGIC:
        raise RecordingError(f"{path}: not an MCAP file (it does not start with the MCAP magic bytes).")
    return path


_SEGMENT_NAME = re.compile(r"^(?P<stem>.+?)(?:\.seg(?P<k>[0-9]+))?\.mcap$")


def recording_segments(paths: Path | Sequence[Path]) -> list[Path]:
    """The recordings that ``paths`` name, in playing order: a file as it is; a run
    directory as its recording and the segments its resumed runs added (``run.mcap``,
    ``run.seg1.mcap``, ...).  RecordingError for a directory with none, or with several
    recordings that are not segments of one."""
    out: list[Path] = []
    for path in [Path(paths)] if isinstance(paths, (str, Path)) else [Path(p) for p in paths]:
        if not path.is_dir():
            out.append(check_recording(path))
            continue
        groups: dict[str, list[tuple[int, Path]]] = {}
        for f in path.iterdir():
            m = _SEGMENT_NAME.match(f.name)
            if m and f.is_file():
                groups.setdefault(m["stem"], []).append((int(m["k"] or 0), f))
        if not groups:
            raise RecordingError(f"{path}: the directory holds no .mcap recording; a run records one with an "
                                 "output of type mcap (outputs: [{type: mcap}]; `mpsframe info sink.mcap`).")
        if len(groups) > 1:
            names = ", ".join(f"{stem}.mcap" for stem in sorted(groups))
            raise RecordingError(f"{path}: the directory holds several recordings ({names}); name the file(s).")
        out.extend(check_recording(f) for _, f in sorted(next(iter(groups.values()))))
    if not out:
        raise RecordingError("no recording was named.")
    return out


def iter_segments(paths: Sequence[Path], topics: list[str] | None = None) -> Iterator[tuple[Any, Any, Any]]:
    """``(schema, channel, message)`` of each recording in turn, each in log-time order
    (the segments of a resumed run follow each other in time)."""
    for path in paths:
        yield from iter_messages(path, topics)


def _has_summary(fh) -> bool:
    from mcap.reader import SeekingReader

    try:
        SeekingReader(fh).get_summary()
        return True
    except Exception:  # truncated: no footer, garbage where the footer should be
        return False
    finally:
        fh.seek(0)


def iter_messages(path: Path, topics: list[str] | None = None) -> Iterator[tuple[Any, Any, Any]]:
    """``(schema, channel, message)`` in log-time order.

    A complete file is read through its index; a truncated one (killed writer)
    linearly, stopping quietly at the first incomplete record.
    """
    require_mcap()
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, SeekingReader

    with open(check_recording(path), "rb") as fh:
        if _has_summary(fh):
            yield from SeekingReader(fh).iter_messages(topics=topics, log_time_order=True)
            return
        try:
            yield from NonSeekingReader(fh).iter_messages(topics=topics, log_time_order=False)
        except McapError:  # EndOfFile or a torn record at the cut
            return


def iter_decoded(path: Path | Sequence[Path], topics: list[str] | None = None) -> Iterator[tuple[Any, Any, Any, Any]]:
    """``(schema, channel, message, decoded)`` of one recording or of several in turn,
    decoded with mcap_ros2's DecoderFactory."""
    from mcap_ros2.decoder import DecoderFactory

    factory = DecoderFactory()
    paths = [path] if isinstance(path, (str, Path)) else list(path)
    for schema, channel, message in iter_segments(paths, topics):
        dec = factory.decoder_for(channel.message_encoding, schema)
        yield schema, channel, message, (dec(message.data) if dec else None)


def list_channels(path: Path) -> list[tuple[Any, Any]]:
    """``(schema, channel)`` of every channel, from the summary or, for a truncated
    file, by one linear pass."""
    require_mcap()
    from mcap.exceptions import McapError
    from mcap.reader import SeekingReader
    from mcap.records import Channel, Schema
    from mcap.stream_reader import StreamReader

    with open(check_recording(path), "rb") as fh:
        if _has_summary(fh):
            summary = SeekingReader(fh).get_summary()
            if summary is not None and summary.channels:
                return [(summary.schemas.get(c.schema_id), c) for c in summary.channels.values()]
            fh.seek(0)
        schemas: dict[int, Any] = {}
        channels: dict[int, Any] = {}
        try:
            for rec in StreamReader(fh).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
        except McapError:
            pass
        return [(schemas.get(c.schema_id), c) for c in channels.values()]


def read_metadata(path: Path) -> dict[str, dict[str, str]]:
    """All metadata records by name (tolerant of a truncated file)."""
    return {m.name: dict(m.metadata) for m in _iter_records(path, "metadata")}


def read_attachments(path: Path) -> dict[str, bytes]:
    """All attachments by name (tolerant of a truncated file)."""
    return {a.name: bytes(a.data) for a in _iter_records(path, "attachments")}


def _iter_records(path: Path, kind: str) -> Iterator[Any]:
    require_mcap()
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, SeekingReader

    with open(check_recording(path), "rb") as fh:
        if _has_summary(fh):
            reader = SeekingReader(fh)
        else:
            reader = NonSeekingReader(fh)
        it = reader.iter_metadata() if kind == "metadata" else reader.iter_attachments()
        try:
            yield from it
        except McapError:
            return


__all__ = ["McapSink", "McapParams", "RecordingError", "Cut", "check_recording", "cut_after", "iter_messages",
           "iter_segments", "recording_segments",
           "iter_decoded", "list_channels", "read_metadata", "read_attachments"]

"""``mpsframe export RUN.mcap --rrd OUT.rrd``: convert a recording to rerun.

Decodes the recording with ``mcap_ros2`` (no ROS install needed) and writes it with
the ``rerun`` sink's :class:`~mpsframe.sinks.rerun_sink.RerunWriter`, so the .rrd has
the same entities as a live ``rerun`` sink: one ``particles`` row per PointCloud2
message (stamp = simulated time), ``gauges/<name>`` per gauge message,
``gauge_velocity/<name>/<u|v>`` (or ``gauge_surface_velocity/...``) per gauge velocity
message, ``sections/<name>`` per discharge message, ``probes/<name>`` per pressure message and
``inflows/<name>/<discharge|volume|depth>``
per inflow message (each at the time of the
``/clock`` message before it, else its log time), and the measured series and config
from the ``mpsframe.run`` / ``mpsframe.config`` metadata.  Several recordings, or a run
directory (its ``run.mcap`` and the ``run.seg<k>.mcap`` of each resumed segment), go into
one .rrd: the run info and config of the first, the summary of the last that has one.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import numpy as np

from mpsframe.sinks import mcap_sink, ros_messages as rm
from mpsframe.sinks.base import VELOCITY_LAYER_FIELDS
from mpsframe.sinks.rerun_sink import RerunWriter, require_rerun


def _columns(cloud: dict[str, np.ndarray], names: tuple[str, ...], dim: int) -> np.ndarray:
    n = len(next(iter(cloud.values()))) if cloud else 0
    cols = [cloud.get(k, np.zeros(n, np.float32)) for k in names[:dim]]
    return np.stack(cols, axis=1) if cols else np.zeros((n, dim), np.float32)


def export_rrd(path: Path | Sequence[Path], out: Path, *, color_by: str = "speed", application_id: str = "mpsframe",
               recording_id: str | None = None) -> dict[str, int]:
    """Write ``out`` from ``path`` (a recording, several, or a run directory); returns
    ``{"clouds": .., "gauges": .., "gauge_velocity": .., "discharges": .., "pressures": ..,
    "inflows": .., "skipped": ..}``."""
    paths = mcap_sink.recording_segments(path)
    mcap_sink.require_mcap()
    require_rerun()
    metas = [mcap_sink.read_metadata(p) for p in paths]
    meta = metas[0]
    summaries = [m["mpsframe.summary"] for m in metas if "mpsframe.summary" in m]
    run = meta.get("mpsframe.run", {})
    dim = int(run.get("dim", 3))
    gauge_names = tuple(json.loads(run.get("gauge_names", "[]")))
    writer = RerunWriter(Path(out), application_id=application_id, recording_id=recording_id or paths[0].stem,
                         dim=dim, gauge_names=gauge_names, color_by=color_by)
    counts = {"clouds": 0, "gauges": 0, "gauge_velocity": 0, "discharges": 0, "pressures": 0, "inflows": 0,
              "skipped": 0}
    topics = json.loads(run.get("topics", "{}"))
    velocity_topics = {topic: field for field, topic in topics.items() if field in VELOCITY_LAYER_FIELDS.values()}
    # topics of one value per named site: the writer's method and the count they add to
    site_topics = {topics[f]: (log, f) for f, log in (("discharges", writer.log_discharges),
                                                      ("pressures", writer.log_pressures)) if f in topics}
    inflow_topic = topics.get("inflows")
    try:
        if "mpsframe.config" in meta:
            writer.log_text("run/config", json.loads(meta["mpsframe.config"].get("json", "{}")))
        refs = json.loads(run.get("gauge_references", "{}"))
        if refs:
            writer.log_references({k: (np.array(v["t_s"]), np.array(v["h_m"])) for k, v in refs.items()})
        velocity_refs = json.loads(run.get("gauge_velocity_references", "{}"))
        if velocity_refs:
            writer.log_velocity_references({k: (np.array(v["t_s"]), np.array(v["uv_mps"]))
                                            for k, v in velocity_refs.items()})
        if summaries:
            writer.log_text("run/summary", json.loads(summaries[-1].get("json", "{}")))
        last_clock = None
        for schema, channel, msg, dec in mcap_sink.iter_decoded(paths):
            kind = getattr(schema, "name", "")
            if dec is None:
                counts["skipped"] += 1
            elif kind == rm.CLOCK:
                last_clock = dec.clock.sec + dec.clock.nanosec * 1e-9
            elif kind == rm.POINTCLOUD2:
                c = rm.decode_cloud(dec)
                n = int(dec.width) * int(dec.height)
                writer.log_cloud(rm.cloud_time(dec), None, _columns(c, ("x", "y", "z"), dim),
                                 _columns(c, ("vx", "vy", "vz"), dim), c.get("pressure", np.zeros(n, np.float32)),
                                 c.get("type", np.zeros(n, np.uint8)))
                counts["clouds"] += 1
            elif kind == rm.FLOAT32_MULTI_ARRAY:
                t = last_clock if last_clock is not None else msg.log_time * 1e-9
                if channel.topic in velocity_topics:
                    names, uv = rm.decode_gauge_velocity(dec)
                    writer.log_gauge_velocity(t, None, velocity_topics[channel.topic], uv, names)
                    counts["gauge_velocity"] += 1
                elif channel.topic in site_topics:
                    log, field = site_topics[channel.topic]
                    log(t, None, np.array(dec.data, np.float64), tuple(rm.gauge_names_of(dec)))
                    counts[field] += 1
                elif channel.topic == inflow_topic:
                    names, columns, rows = rm.decode_table(dec)
                    writer.log_inflows(t, None, rows, names, columns)
                    counts["inflows"] += 1
                else:
                    writer.log_gauges(t, None, np.array(dec.data, np.float64), tuple(rm.gauge_names_of(dec)))
                    counts["gauges"] += 1
            else:
                counts["skipped"] += 1
    finally:
        writer.close()
    return counts

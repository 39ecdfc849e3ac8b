"""``rerun`` sink: the particle cloud and gauge series in ``<run_dir>/run.rrd``.

Entities: ``particles`` (Points3D, coloured by ``color_by``: speed in m/s, pressure in
Pa, or particle type), ``gauges/<name>`` (Scalars, water depth in m) on the
``sim_time`` timeline (a duration, s) and the ``step`` timeline, and, when the scene
names measured data for a gauge, ``gauges/<name>/measured`` (sent once with
``send_columns``).  For each layer named in ``gauge_velocity``,
``gauge_velocity/<name>/<u|v>`` (depth-averaged) or ``gauge_surface_velocity/<name>/<u|v>``
(Scalars, m/s; no value where the gauge is dry), and measured velocities, where the scene
names them, under ``gauge_velocity_measured/<name>/<u|v>``; with ``discharge: true``,
``sections/<name>`` (Scalars, m²/s per unit width in 2D, m³/s in 3D); with ``pressures:
true``, ``probes/<name>`` (Scalars, Pa); with ``inflows:
true``, ``inflows/<name>/discharge`` (Scalars, m²/s, m³/s), ``inflows/<name>/volume``
(the volume entered, m², m³) and ``inflows/<name>/depth`` (the depth it enters through,
m).  ``run/config`` and
``run/summary`` hold the resolved config and the run summary as JSON text.  2D runs use the layout of
:func:`~mpsframe.sinks.ros_messages.as_xyz` (x, vertical, 0) with a Y-up view.

A continued run (``mpsframe resume``) records into ``run.seg<k>.rrd`` and first cuts
the earlier segments' files back to the simulated time it resumes from
(:mod:`mpsframe.sinks.rrd_cut`).

``rerun.log`` keeps a reference to the numpy buffers it is given, so everything
logged here is a fresh array, never a view of a buffer that is later overwritten.
Drop policy: never drops (``block``).
"""
from __future__ import annotations

import importlib.util
import json
import platform
import re
import sys
from pathlib import Path
from typing import Any, ClassVar, Literal, Mapping, Sequence

import numpy as np
from pydantic import Field, field_validator

from mpsframe.sinks import ros_messages as rm
from mpsframe.sinks.base import (INFLOW_COLUMNS, VELOCITY_COMPONENTS, Frame, RunInfo, Sink, SinkUnavailable,
                                 cut_earlier_segments)
from mpsframe.sinks.registry import SINKS
from mpsframe.sinks.rrd_cut import cut_rrd_after

INSTALL_HINT = "install the recording extra: pip install -e '.[record]'"

# viridis at 9 stops, interpolated to a 256-entry table
_VIRIDIS = np.array([
    [68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
    [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]], float)
_LUT = np.stack([np.interp(np.linspace(0, 8, 256), np.arange(9), _VIRIDIS[:, c]) for c in range(3)], 1)
_LUT_PACKED = ((_LUT[:, 0].astype(np.uint32) << 24) | (_LUT[:, 1].astype(np.uint32) << 16)
               | (_LUT[:, 2].astype(np.uint32) << 8) | np.uint32(255))
_TYPE_COLORS = np.array([0x1E78E6FF, 0x969696FF, 0x505050FF, 0xFF00FFFF], np.uint32)  # fluid, wall, dummy, other


def require_rerun() -> None:
    """SinkUnavailable, with what to install, where rerun-sdk is missing."""
    if importlib.util.find_spec("rerun") is not None:
        return
    if sys.version_info < (3, 11):  # the record extra installs rerun-sdk only from 3.11 (pyproject.toml)
        raise SinkUnavailable(
            f"the 'rerun-sdk' package is not installed: the release mpsframe records with (0.41) needs Python "
            f"3.11 or later, and this is Python {platform.python_version()}; record to MCAP here (the mcap "
            "sink), or install the recording extra under Python 3.11 or later: pip install -e '.[record]'")
    raise SinkUnavailable(f"the 'rerun-sdk' package is not installed; {INSTALL_HINT}")


def entity_part(name: str) -> str:
    """A gauge name as one entity path part."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "_"


class RerunWriter:
    """Writes frames to an .rrd through a private RecordingStream (sink and export)."""

    def __init__(self, path: Path, *, application_id: str, recording_id: str, dim: int,
                 gauge_names: Sequence[str], color_by: str = "speed",
                 color_range: tuple[float, float] | None = None, point_radius: float | None = None):
        require_rerun()
        import rerun as rr

        self.rr = rr
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(application_id, recording_id=recording_id)
        self.rec.save(str(self.path))
        self.dim = dim
        self.gauge_names = tuple(gauge_names)
        self.color_by = color_by
        self.color_range = color_range
        self._seen = [np.inf, -np.inf]  # running value range for automatic colouring
        self.point_radius = point_radius
        self.frames = 0
        view = rr.ViewCoordinates.RIGHT_HAND_Y_UP if dim == 2 else rr.ViewCoordinates.RIGHT_HAND_Z_UP
        self.rec.log("/", view, static=True)
        for g in self.gauge_names:
            self.rec.log(f"gauges/{entity_part(g)}", rr.SeriesLines(names=f"{g} (simulated)"), static=True)

    def log_text(self, entity: str, obj: Any) -> None:
        text = obj if isinstance(obj, str) else json.dumps(obj, indent=2, sort_keys=True, default=str)
        self.rec.log(entity, self.rr.TextDocument(text, media_type="text/plain"), static=True)

    def log_references(self, refs: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> None:
        """Measured (t_s, h_m) series beside the simulated gauges."""
        rr = self.rr
        for g, (t, h) in refs.items():
            ent = f"gauges/{entity_part(g)}/measured"
            self.rec.log(ent, rr.SeriesPoints(names=f"{g} (measured)", marker_sizes=2.0), static=True)
            t = np.array(t, np.float64)
            h = np.array(h, np.float64)
            self.rec.send_columns(ent, indexes=[rr.TimeColumn("sim_time", duration=t)],
                                  columns=rr.Scalars.columns(scalars=h))

    def log_velocity_references(self, refs: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> None:
        """Measured (t_s, (n, C) velocity in m/s) series, one entity per component."""
        rr = self.rr
        for g, (t, uv) in refs.items():
            t = np.array(t, np.float64)
            uv = np.array(uv, np.float64).reshape(len(t), -1)
            for c in range(min(uv.shape[1], self.dim - 1)):
                comp = VELOCITY_COMPONENTS[c]
                ent = f"gauge_velocity_measured/{entity_part(g)}/{comp}"
                self.rec.log(ent, rr.SeriesPoints(names=f"{g} {comp} (measured)", marker_sizes=2.0), static=True)
                self.rec.send_columns(ent, indexes=[rr.TimeColumn("sim_time", duration=t)],
                                      columns=rr.Scalars.columns(scalars=uv[:, c].copy()))

    def log_gauge_velocity(self, t: float, step: int | None, field: str, values: np.ndarray,
                           names: Sequence[str] | None = None) -> None:
        """A (G, C) gauge velocity (m/s) of frame field ``field``; a dry gauge (nan) logs nothing."""
        self._time(t, step)
        names = names or self.gauge_names
        vals = np.asarray(values, float).reshape(len(names), -1)
        for g, row in zip(names, vals):
            for comp, u in zip(VELOCITY_COMPONENTS, row):
                if np.isfinite(u):
                    self.rec.log(f"{field}/{entity_part(g)}/{comp}", self.rr.Scalars(float(u)))

    def log_discharges(self, t: float, step: int | None, values: np.ndarray, names: Sequence[str]) -> None:
        """The discharge through each section (m^2/s in 2D, m^3/s in 3D)."""
        self._log_per_site("sections", t, step, values, names)

    def log_pressures(self, t: float, step: int | None, values: np.ndarray, names: Sequence[str]) -> None:
        """The pressure at each probe (Pa)."""
        self._log_per_site("probes", t, step, values, names)

    def _log_per_site(self, entity: str, t: float, step: int | None, values: np.ndarray, names: Sequence[str]) -> None:
        """One Scalars value per named site, under ``<entity>/<name>``."""
        self._time(t, step)
        for s, v in zip(names, np.asarray(values, float)):
            self.rec.log(f"{entity}/{entity_part(s)}", self.rr.Scalars(float(v)))

    def log_inflows(self, t: float, step: int | None, values: np.ndarray, names: Sequence[str],
                    columns: Sequence[str] = INFLOW_COLUMNS) -> None:
        """Each inflow's (discharge now, volume entered, depth entered through) row: m²/s,
        m² and m in 2D, m³/s, m³ and m in 3D (``columns``: a recording's own, which may
        be older)."""
        self._time(t, step)
        for name, row in zip(names, np.asarray(values, float).reshape(len(names), -1)):
            for column, value in zip(columns, row):
                self.rec.log(f"inflows/{entity_part(name)}/{column}", self.rr.Scalars(float(value)))

    def _time(self, t: float, step: int | None) -> None:
        self.rec.set_time("sim_time", duration=float(t))
        if step is not None:
            self.rec.set_time("step", sequence=int(step))

    def _colors(self, v: np.ndarray, p: np.ndarray, types: np.ndarray) -> np.ndarray | None:
        if self.color_by == "none":
            return None
        if self.color_by == "type":
            return _TYPE_COLORS[np.clip(types.astype(np.int64), 0, 3)]
        val = np.linalg.norm(v, axis=1) if self.color_by == "speed" else np.asarray(p, float)
        if self.color_range is not None:
            lo, hi = self.color_range
        else:
            if len(val):
                self._seen = [min(self._seen[0], float(val.min())), max(self._seen[1], float(val.max()))]
            lo, hi = self._seen if np.isfinite(self._seen[0]) else (0.0, 1.0)
        span = hi - lo if hi > lo else 1.0
        idx = np.clip(((val - lo) * (255.0 / span)).astype(np.int64), 0, 255)
        return _LUT_PACKED[idx]

    def _radius(self, x: np.ndarray, types: np.ndarray) -> float:
        """Half the mean spacing, estimated from the fluid's bounding box (m)."""
        pts = x[types == 0] if np.any(types == 0) else x
        if len(pts) < 2:
            return 0.01
        ext = np.ptp(pts, axis=0)
        ext = ext[ext > 0]
        if len(ext) == 0:
            return 0.01
        return 0.5 * float(np.prod(ext) / len(pts)) ** (1.0 / len(ext))

    def log_cloud(self, t: float, step: int | None, x: np.ndarray, v: np.ndarray, p: np.ndarray,
                  types: np.ndarray) -> None:
        """One cloud; x, v are (N, D) in the run's dimension."""
        if self.point_radius is None:
            self.point_radius = self._radius(np.asarray(x), np.asarray(types))
        self._time(t, step)
        xyz = rm.as_xyz(x)  # a fresh float32 (N, 3) array: safe to hand over
        colors = self._colors(np.asarray(v), p, np.asarray(types))
        self.rec.log("particles", self.rr.Points3D(xyz, colors=colors, radii=self.point_radius))
        self.frames += 1

    def log_gauges(self, t: float, step: int | None, values: np.ndarray, names: Sequence[str] | None = None) -> None:
        self._time(t, step)
        for g, h in zip(names or self.gauge_names, np.asarray(values, float)):
            self.rec.log(f"gauges/{entity_part(g)}", self.rr.Scalars(float(h)))

    def flush(self) -> None:
        """Hand everything logged so far to the file (rerun batches it in memory first)."""
        self.rec.flush(timeout_sec=120.0)

    def close(self) -> None:
        self.flush()
        self.rec.disconnect()


class RerunParams(rm.SeriesCloudParams):
    """Keys of the ``rerun`` sink."""

    filename: str = Field("run.rrd", description="file name, relative to the run directory")
    # an empty id failed at the open, with rerun's own exception printed after the refusal
    application_id: str = Field("mpsframe", min_length=1, description="rerun application id")
    recording_id: str | None = Field(None, min_length=1, description="null: the run directory's name")
    color_by: Literal["speed", "pressure", "type", "none"] = Field("speed", description="point colour")
    color_range: tuple[float, float] | None = Field(
        None, description="[low, high] of the colour map, low < high (null: the range seen so far)"
    )
    point_radius: float | None = Field(None, gt=0, description="m (null: half the estimated spacing)")

    @field_validator("color_range")
    @classmethod
    def _range_ordered(cls, v):
        if v is not None and not v[0] < v[1]:  # it coloured every point the same, or the map upside down
            raise ValueError(f"color_range {list(v)} must be [low, high] with low < high")
        return v


@SINKS.register
class RerunSink(Sink):
    """Particle cloud (Points3D) and gauge series in a rerun .rrd file."""

    name: ClassVar[str] = "rerun"
    Params: ClassVar[type] = RerunParams
    wants: ClassVar[frozenset[str]] = frozenset({"x", "v", "p", "type", "gauges"})
    path_keys: ClassVar[tuple[str, ...]] = ("filename",)

    def __init__(self, params: RerunParams):
        super().__init__(params)
        self._w: RerunWriter | None = None
        self.path: Path | None = None
        self.velocity_fields = params.velocity_fields()
        self.measured_fields = params.measured_fields()
        self.cut_notes: list[str] = []  # what open() did to the earlier segments' files

    @classmethod
    def check_available(cls) -> None:
        require_rerun()

    def notes(self) -> list[str]:
        return list(self.cut_notes)

    def fields_wanted(self) -> frozenset[str]:
        return self.wants | frozenset(self.measured_fields)

    def open(self, run: RunInfo) -> None:
        p = self.params
        self.path = run.output_path(p.filename)
        recording_id = p.recording_id or Path(run.run_dir).resolve().name
        self.cut_notes = cut_earlier_segments(run, p.filename, self.path, lambda path, t: cut_rrd_after(
            path, t, application_id=p.application_id, recording_id=recording_id))
        self._w = RerunWriter(
            self.path, application_id=p.application_id,
            recording_id=recording_id, dim=run.dim,
            gauge_names=run.gauge_names, color_by=p.color_by, color_range=p.color_range,
            point_radius=p.point_radius,
        )
        self._w.log_text("run/config", dict(run.config))
        if run.gauge_references:
            self._w.log_references(run.gauge_references)
        if self.velocity_fields and run.gauge_velocity_references:
            self._w.log_velocity_references(run.gauge_velocity_references)
        self._cloud_due = rm.CloudSchedule(p.cloud_every_s)
        self._section_names = tuple(run.section_names)
        self._probe_names = tuple(run.probe_names)
        self._inflow_names = tuple(run.inflow_names)

    def write(self, frame: Frame) -> None:
        f = frame.fields
        if "gauges" in f and len(f["gauges"]):
            self._w.log_gauges(frame.t, frame.step, f["gauges"])
        for name in self.velocity_fields:
            if name in f and len(f[name]):
                self._w.log_gauge_velocity(frame.t, frame.step, name, f[name])
        if "discharges" in self.measured_fields and "discharges" in f:
            self._w.log_discharges(frame.t, frame.step, f["discharges"], self._section_names)
        if "pressures" in self.measured_fields and "pressures" in f:
            self._w.log_pressures(frame.t, frame.step, f["pressures"], self._probe_names)
        if "inflows" in self.measured_fields and "inflows" in f:
            self._w.log_inflows(frame.t, frame.step, f["inflows"], self._inflow_names)
        if "x" in f and self._cloud_due.due(frame.t):
            c = rm.select(f, rm.type_mask(f["type"], self.params.cloud_types))
            self._w.log_cloud(frame.t, frame.step, c["x"], c["v"], c["p"], c["type"])

    def flush(self) -> None:
        if self._w is not None:
            self._w.flush()

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._w is None:
            return
        try:
            if summary is not None:
                self._w.log_text("run/summary", dict(summary))
        finally:
            self._w.close()
            self._w = None

    def describe_outputs(self) -> list[str]:
        return [str(self.path)] if self.path else []

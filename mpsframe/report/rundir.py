"""Read-only access to a run directory written by ``mpsframe run``.

Layout: ``config.resolved.yaml``, ``gauges.csv`` (``t_s,<gauge>...``, depth in m),
``snapshots/index.csv`` (``step,t_s,file``) + ``snapshots/*.npz`` (t, step, x, v, p, type,
surface), ``summary.json`` (status, t_reached, end_time...); the gauge series and the
snapshots are read from the file and folder the run's outputs name, where they name
others.  Everything except the config may be missing or cut short (a run that was
stopped or killed); the record is then partial.
"""
from __future__ import annotations

import copy
import csv
import json
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np
from pydantic import ValidationError

from mpsframe.assembly.preflight import report_reference_problem
from mpsframe.config import ConfigError, apply_overrides, read_yaml
from mpsframe.config.loader import LineMap, explain_validation_error, mark_overridden, override_reaches
from mpsframe.config.report import ReportConfig
from mpsframe.processes import is_mpsframe_process
from mpsframe.sinks.discharge_csv import discharge_columns
from mpsframe.sinks.gauge_velocity_csv import velocity_columns
from mpsframe.sinks.pressures_csv import pressure_columns

FLUID, WALL, DUMMY = 0, 1, 2  # particle type codes in snapshots


class ReportError(Exception):
    """The run directory cannot be reported; the message is one paragraph for the user."""


@dataclass(frozen=True)
class SnapshotEntry:
    """One row of snapshots/index.csv: simulated time (s), step, npz path."""

    t: float
    step: int
    path: Path


@dataclass
class RunStatus:
    """Completion of the record; ``partial`` when stopped, failed, killed or short of end_time."""

    status: str
    t_reached: float | None
    end_time: float | None
    partial: bool
    note: str  # one sentence for the user (without the PARTIAL/complete prefix)


@dataclass
class GaugeVelocityFile:
    """One ``gauge_velocity_csv`` output of a run, read back."""

    layer: str  # depth_mean | surface
    file: str
    t: np.ndarray
    uv: dict[str, np.ndarray]  # gauge -> (n, D-1), m/s; nan where dry


@dataclass
class DischargeFile:
    """One ``discharge_csv`` output of a run, read back."""

    file: str
    t: np.ndarray
    q: dict[str, np.ndarray]  # section -> discharge, m^2/s (2D, per unit width) or m^3/s (3D)


@dataclass
class PressureFile:
    """One ``pressures_csv`` output of a run, read back."""

    file: str
    t: np.ndarray
    p: dict[str, np.ndarray]  # probe -> pressure, Pa


@dataclass
class RunDir:
    """A loaded run directory (config, gauges, snapshot index, status); snapshots load lazily."""

    path: Path
    config: dict[str, Any]
    report: ReportConfig
    dimension: int
    name: str
    gauge_specs: list[dict[str, Any]]
    l0: float | None
    gauge_t: np.ndarray | None
    gauge_h: dict[str, np.ndarray]
    snapshots: list[SnapshotEntry]
    status: RunStatus
    notes: list[str] = field(default_factory=list)
    #: each gauge_velocity_csv output of the run that wrote a file: its layer, file, t (s)
    #: and {gauge: (n, D-1) plan velocity, m/s}
    velocities: list[GaugeVelocityFile] = field(default_factory=list)
    #: each discharge_csv output of the run that wrote a file (the one a scene with
    #: sections gets on its own included)
    discharges: list[DischargeFile] = field(default_factory=list)
    #: each pressures_csv output of the run that wrote a file (the one a scene with probes
    #: gets on its own included)
    pressures: list[PressureFile] = field(default_factory=list)

    def load_snapshot(self, entry: SnapshotEntry) -> dict[str, np.ndarray]:
        """Arrays of one snapshot (x, v, type, surface, t...)."""
        try:
            with np.load(entry.path) as z:
                return {k: z[k] for k in z.files}
        except Exception as exc:  # corrupt/truncated file of a killed run
            raise ReportError(f"Snapshot {entry.path} cannot be read ({exc}).") from None

    def nearest_snapshot(self, t: float) -> SnapshotEntry | None:
        """The snapshot closest in time to ``t`` (s), or None without snapshots."""
        if not self.snapshots:
            return None
        return min(self.snapshots, key=lambda e: (abs(e.t - t), e.t))


def open_run_dir(path: str | Path, overrides: Iterable[str] = ()) -> RunDir:
    """Load a run directory; raise ReportError with a readable paragraph if it is not one.

    ``overrides`` (``report.key=value``, as ``--set``) change the report section only: the
    run itself is what it was."""
    p = Path(path)
    if not p.exists():
        raise ReportError(f"Run directory '{p}' does not exist. Give the folder that "
                          "`mpsframe run` wrote (it holds config.resolved.yaml).")
    cfg_path = p / "config.resolved.yaml"
    if not p.is_dir() or not cfg_path.is_file():
        raise ReportError(
            f"'{p}' is not a run directory: it has no config.resolved.yaml. A run directory is "
            "the folder `mpsframe run` writes, holding config.resolved.yaml, gauges.csv, "
            "snapshots/ and summary.json.")
    config, lines = _read_yaml(cfg_path)
    scene = config.get("scene") or {}
    overrides = list(overrides)
    # a copy: the run's own section stays as it ran (nested keys too), for the references' check below
    report_section = _override_report(copy.deepcopy(config.get("report") or {}), overrides)
    try:
        report = ReportConfig.model_validate(report_section)
    except ValidationError as exc:
        # named as a scene file's keys are: its line in the file, or the --set that gave it
        explained = explain_validation_error(exc, mark_overridden(lines, overrides), cfg_path.name, ("report",),
                                             ReportConfig)
        reasons = explained.removeprefix("invalid config: ")
        raise ReportError(f"The report section of {cfg_path} is invalid: {reasons}") from None
    _check_overridden_references(cfg_path, config, report, overrides)
    notes: list[str] = []
    gauge_t, gauge_h = _read_gauges(p, config, notes)
    snaps = _read_snapshots(p, config, notes)
    dim = scene.get("dimension")
    if dim not in (2, 3):
        dim = _infer_dimension(snaps)
        notes.append(f"scene.dimension missing from the config; using {dim} (from the snapshots).")
    l0 = (config.get("numerics") or {}).get("l0")
    status = _read_status(p / "summary.json", config, gauge_t, snaps)
    return RunDir(
        path=p, config=config, report=report, dimension=int(dim), name=str(scene.get("name", p.name)),
        gauge_specs=list(scene.get("gauges") or []), l0=float(l0) if l0 else None,
        gauge_t=gauge_t, gauge_h=gauge_h, snapshots=snaps, status=status, notes=notes,
        velocities=_read_velocities(p, config, int(dim), notes),
        discharges=_read_discharges(p, config, int(dim), notes),
        pressures=_read_pressures(p, config, notes),
    )


def _series_outputs(path: Path, config: dict[str, Any], sink: str, default_file: str, what: str,
                    notes: list[str], implied: bool = False):
    """``(output spec, file name, t, {column: values})`` of each ``sink`` output of the run
    whose file exists and reads; ``implied``: the run wrote ``default_file`` on its own
    when ``outputs`` lists no such sink."""
    specs = _outputs_of(config, sink)
    if implied and not specs:
        specs = [{"type": sink}]
    for spec in specs:
        name = str(spec.get("file") or default_file)
        if not (path / name).is_file():
            notes.append(f"no {name}: that {what} output is skipped.")
            continue
        t, cols = _read_series_csv(path / name, notes)
        if t is not None:
            yield spec, name, t, cols


def _outputs_of(config: dict[str, Any], sink: str) -> list[dict[str, Any]]:
    """The run's ``outputs`` entries of the type ``sink``."""
    return [o for o in config.get("outputs") or [] if isinstance(o, dict) and o.get("type") == sink]


def _scene_names(config: dict[str, Any], key: str) -> list[str]:
    return [str(s.get("name")) for s in (config.get("scene") or {}).get(key) or [] if isinstance(s, dict)]


def _site_series(path: Path, config: dict[str, Any], key: str, columns, sink: str, default_file: str, what: str,
                 notes: list[str]):
    """``(file name, t, {site: values})`` of each ``sink`` output of the run, one value per
    site of ``scene.<key>`` in its ``columns(names)``; a scene with such sites and no such
    output wrote ``default_file`` on its own."""
    names = _scene_names(config, key)
    return [(name, t, {s: cols[c] for s, c in zip(names, columns(names)) if c in cols})
            for _, name, t, cols in _series_outputs(path, config, sink, default_file, what, notes,
                                                    implied=bool(names))]


def _read_discharges(path: Path, config: dict[str, Any], dim: int, notes: list[str]) -> list[DischargeFile]:
    """The files of the run's ``discharge_csv`` outputs (sinks/discharge_csv.py)."""
    return [DischargeFile(file=name, t=t, q=q)
            for name, t, q in _site_series(path, config, "sections", lambda s: discharge_columns(s, dim),
                                           "discharge_csv", "discharge.csv", "discharge", notes)]


def _read_pressures(path: Path, config: dict[str, Any], notes: list[str]) -> list[PressureFile]:
    """The files of the run's ``pressures_csv`` outputs (sinks/pressures_csv.py)."""
    return [PressureFile(file=name, t=t, p=p)
            for name, t, p in _site_series(path, config, "probes", pressure_columns, "pressures_csv",
                                           "pressures.csv", "pressure", notes)]


def _read_velocities(path: Path, config: dict[str, Any], dim: int, notes: list[str]) -> list[GaugeVelocityFile]:
    """The files of the run's ``gauge_velocity_csv`` outputs (sinks/gauge_velocity_csv.py)."""
    gauges = _scene_names(config, "gauges")
    out = []
    for spec, name, t, cols in _series_outputs(path, config, "gauge_velocity_csv", "gauge_velocity.csv",
                                               "gauge velocity", notes):
        uv = {g: np.column_stack([cols.get(c, np.full(len(t), math.nan)) for c in velocity_columns([g], dim)])
              for g in gauges if any(c in cols for c in velocity_columns([g], dim))}
        out.append(GaugeVelocityFile(layer=str(spec.get("layer") or "depth_mean"), file=name, t=t, uv=uv))
    return out


def _check_overridden_references(cfg_path: Path, config: dict[str, Any], report: ReportConfig,
                                 overrides: list[str]) -> None:
    """ReportError where a --set gave the report a reference it cannot score (an unknown
    front, a clock gauge without a measured series), as ``mpsframe check`` refuses it in a
    scene file.  A problem the run's own config has (a dataset renamed since) stays a
    note of its section, so the rest of the report is still written."""
    if not overrides:
        return
    scene = config.get("scene") or {}
    problem = report_reference_problem(report, scene)
    if problem is None:
        return
    try:
        before = report_reference_problem(ReportConfig.model_validate(config.get("report") or {}), scene)
    except ValidationError:
        before = None
    if problem == before:
        return
    key, why = problem
    given = [o for o in overrides if override_reaches(o, key)] or overrides
    raise ReportError(f"The report section of {cfg_path} is invalid: {key} (from --set "
                      f"{', '.join(repr(o) for o in given)}): {why}")


def _override_report(section: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    for item in overrides:
        if not item.split("=", 1)[0].strip().startswith("report."):
            raise ReportError(f"--set '{item}': a report can change only keys of its report section "
                              "(report.arrival_tolerance_s=0.2, report.profile_times=[1, 2]); the run is what it was.")
    try:
        return apply_overrides({"report": section}, overrides)["report"]
    except ConfigError as exc:
        raise ReportError(str(exc)) from None


def _read_yaml(path: Path) -> tuple[dict[str, Any], LineMap]:
    """The run's resolved config and the line of each key in it."""
    try:
        return read_yaml(path)
    except ConfigError as exc:
        raise ReportError(str(exc)) from None


def _read_gauges(path: Path, config: dict[str, Any], notes: list[str]) -> tuple[np.ndarray | None, dict[str, np.ndarray]]:
    """The depths (t, {gauge: h}) of the run's ``gauges_csv`` output (gauges.csv, which a
    scene with gauges writes on its own, unless ``outputs`` names another file); of several,
    the one with the most samples.  A cut-off last line (killed run) is skipped."""
    found = [(name, t, cols) for _, name, t, cols in
             _series_outputs(path, config, "gauges_csv", "gauges.csv", "gauge", notes,
                             implied=bool(_scene_names(config, "gauges")))]
    if not found:
        notes.append("no gauge series: gauge figures and metrics skipped.")
        return None, {}
    name, t, cols = max(found, key=lambda f: len(f[1]))
    if len(found) > 1:
        notes.append(f"the run wrote {len(found)} gauge series; the report reads {name}, which has the most samples.")
    return t, cols


def _read_series_csv(path: Path, notes: list[str]) -> tuple[np.ndarray | None, dict[str, np.ndarray]]:
    """A ``t_s,<column>...`` CSV -> (t sorted, {column: values}); empty cells are nan and a
    cut-off last line (killed run) is skipped."""
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows or not rows[0] or rows[0][0] != "t_s":
        notes.append(f"{path.name} has no 't_s,...' header: its figures and metrics are skipped.")
        return None, {}
    names = rows[0][1:]
    data = []
    for r in rows[1:]:
        if len(r) != len(rows[0]):
            continue
        try:
            data.append([float(c) if c.strip() else math.nan for c in r])
        except ValueError:
            continue
    arr = np.array(data, dtype=float).reshape(-1, len(rows[0]))
    order = np.argsort(arr[:, 0], kind="stable")
    arr = arr[order]
    return arr[:, 0], {n: arr[:, j + 1] for j, n in enumerate(names)}


def _read_snapshots(path: Path, config: dict[str, Any], notes: list[str]) -> list[SnapshotEntry]:
    """The snapshots of the run's ``snapshots_npz`` output, in the folder it names
    (snapshots/ by default); of several, the one with the most."""
    folders = [str(o.get("directory") or "snapshots") for o in _outputs_of(config, "snapshots_npz")] or ["snapshots"]
    found = [(name, _read_snapshot_index(path / name, name, notes)) for name in folders]
    name, entries = max(found, key=lambda f: len(f[1]))
    if len(found) > 1:
        notes.append(f"the run wrote {len(found)} snapshot series; the report reads {name}/, which has the most.")
    return entries


def _read_snapshot_index(folder: Path, name: str, notes: list[str]) -> list[SnapshotEntry]:
    """``folder``/index.csv rows whose file exists; falls back to scanning *.npz."""
    if not folder.is_dir():
        notes.append(f"no {name}/ folder: snapshot figures skipped.")
        return []
    entries: list[SnapshotEntry] = []
    index = folder / "index.csv"
    if index.is_file():
        missing, broken = [], []
        with open(index, newline="", encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                try:
                    e = SnapshotEntry(float(row["t_s"]), int(float(row["step"])), folder / row["file"])
                except (KeyError, TypeError, ValueError):
                    continue
                if not e.path.is_file():
                    missing.append(e.path.name)
                elif not zipfile.is_zipfile(e.path):  # cut short or damaged since: one would stop the report
                    broken.append(e.path.name)
                else:
                    entries.append(e)
        for files, what in ((missing, "missing"), (broken, "not whole .npz files (cut short or damaged)")):
            if files:
                notes.append(f"{len(files)} snapshot(s) of {name}/index.csv are {what}, and left out: "
                             f"{', '.join(files[:5])}{' ...' if len(files) > 5 else ''}.")
    else:
        notes.append(f"no {name}/index.csv: times read from the .npz files.")
        for f in sorted(folder.glob("*.npz")):
            try:
                with np.load(f) as z:
                    entries.append(SnapshotEntry(float(z["t"]), int(z["step"]), f))
            except Exception:
                continue
    return sorted(entries, key=lambda e: e.t)


def _infer_dimension(snaps: list[SnapshotEntry]) -> int:
    for e in snaps:
        try:
            with np.load(e.path) as z:
                return int(z["x"].shape[1])
        except Exception:
            continue
    return 2


def _read_status(path: Path, config: dict, gauge_t, snaps) -> RunStatus:
    end_cfg = (config.get("run") or {}).get("end_time")
    summary = None
    if path.is_file():
        try:
            summary = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = None
    last = [float(gauge_t[-1])] if gauge_t is not None and len(gauge_t) else []
    last += [snaps[-1].t] if snaps else []
    t_last = max(last) if last else None
    if not isinstance(summary, dict):
        end = float(end_cfg) if end_cfg is not None else None
        return RunStatus("unknown", t_last, end, True,
                         "summary.json is missing or unreadable (the run was probably killed); "
                         f"the record ends at t = {_fmt(t_last)} s of end_time {_fmt(end)} s.")
    status = str(summary.get("status", "unknown"))
    t_reached = summary.get("t_reached", t_last)
    end = summary.get("end_time", end_cfg)
    t_reached = float(t_reached) if t_reached is not None else None
    if status == "running" and t_last is not None:  # its summary is of the start or the last checkpoint
        t_reached = t_last if t_reached is None else max(t_reached, t_last)
    end = float(end) if end is not None else None
    short = (t_reached is not None and end is not None and t_reached < end - (1e-6 * abs(end) + 1e-9))
    partial = status != "completed" or short
    if partial:
        note = f"status '{status}', simulated to t = {_fmt(t_reached)} s of end_time {_fmt(end)} s."
    else:
        note = f"status '{status}', simulated to t = {_fmt(t_reached)} s."
    if status == "running":  # nothing wrote the run's end: killed, or still going
        pid = summary.get("pid")
        note += (f" Process {pid} is still running it." if is_mpsframe_process(pid) else
                 " No process is running it: it was killed ('mpsframe resume' continues it from its last checkpoint).")
    entered = summary.get("injected_particles") or 0
    if entered:
        note += f" {int(entered)} fluid particle(s) entered through the inflows."
    removed = summary.get("removed_particles") or 0
    if removed:
        note += f" {int(removed)} fluid particle(s) left through an open domain boundary and were removed."
    return RunStatus(status, t_reached, end, partial, note)


def _fmt(v: float | None) -> str:
    return "?" if v is None else f"{v:.3f}"

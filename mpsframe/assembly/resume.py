"""Continue a stopped run from its run directory (``mpsframe resume RUN_DIR``).

A run that was stopped (Ctrl-C, SIGTERM, ``max_steps``, a session ending) left
``final_state.npz`` (t, step, x, v, p, type of the last completed step); a run that was
killed left the one of its last checkpoint (``run.checkpoint_every_wall_s``),
``summary.json`` and ``config.resolved.yaml``.  That is the whole state the next step
reads: neighbours, number densities, the free surface and the PPE are recomputed
from x and v each step, and p is only the solver's first guess.  The walls are
rebuilt from the config and checked against the saved ones, so a change of geometry is
refused instead of silently continued; ``--set`` may change stages, physics, run,
outputs and report keys but not the scene (``check_scene_kept``; an inflow's discharge
only after the stopped time, as its buffer's travel is the rate's integral up to it),
and each segment of
the summary lists the changes it ran with.  The continued run appends to the same gauge
series and snapshot index, so the run directory reads as one record.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError

from mpsframe.assembly import rundir
from mpsframe.assembly.inflows import entered_by_layers
from mpsframe.assembly.pipeline import Simulation, SolverStats
from mpsframe.config.loader import override_reaches
from mpsframe.config.models import Inflow
from mpsframe.core.fields import allocate
from mpsframe.geometry.inflow import travelled_by


class ResumeError(rundir.RunDirError):
    """The run directory cannot be continued; ``str()`` is one paragraph for the user."""


@dataclass(frozen=True)
class ResumePoint:
    """The last state of a stopped run and what its summary recorded."""

    run_dir: Path
    t: float  # s
    step: int
    arrays: dict[str, np.ndarray]  # x, v, p, type and, with inflows, inflow (as saved)
    previous: dict[str, Any]  # the summary.json of the stopped run
    changes: tuple[str, ...] = ()  # --set overrides this segment runs with (recorded in its summary)
    config: dict[str, Any] | None = None  # the config.resolved.yaml the stopped run ran with


def load_resume_point(run_dir: Path, changes: tuple[str, ...] = ()) -> ResumePoint:
    """Read final_state.npz and summary.json; ResumeError names the missing piece.

    A failed run is continued only with ``changes`` (``--set``), e.g. a particle that left
    the domain and ``scene.domain.remove_outside=true``: unchanged, it would fail again."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ResumeError(f"cannot resume {run_dir}: no such run directory.")
    if (run_dir / rundir.SUMMARY_FILE).is_file() and not (run_dir / rundir.FINAL_STATE_FILE).is_file():
        try:
            status = rundir.read_summary(run_dir).get("status")
        except (ValueError, OSError):
            status = None
        if status == "running":  # killed (or still going) before its first checkpoint
            raise ResumeError(f"cannot resume {run_dir}: it has no {rundir.FINAL_STATE_FILE} yet; the run was killed, "
                              "or is still going, before its first checkpoint (run.checkpoint_every_wall_s), so there "
                              "is no state to continue from. Start it anew with 'mpsframe run'.")
    for name in (rundir.CONFIG_FILE, rundir.SUMMARY_FILE, rundir.FINAL_STATE_FILE):
        if not (run_dir / name).is_file():
            raise ResumeError(f"cannot resume {run_dir}: it has no {name} (only a run directory written by "
                              "'mpsframe run' can be continued).")
    try:
        previous = rundir.read_summary(run_dir)
        with np.load(run_dir / rundir.FINAL_STATE_FILE) as data:
            arrays = {k: np.array(data[k]) for k in ("x", "v", "p", "type")}
            if "inflow" in data.files:
                arrays["inflow"] = np.array(data["inflow"])
            t, step = float(data["t"]), int(data["step"])
            # a run killed after a checkpoint: summary.json went on past the saved state,
            # whose own summary (the counts, the inflows' travel) is the one to continue from
            if previous.get("steps") != step and "summary" in data.files:
                previous = json.loads(str(data["summary"]))
        config = yaml.safe_load((run_dir / rundir.CONFIG_FILE).read_text(encoding="utf-8"))
    except (ValueError, KeyError, OSError, yaml.YAMLError) as exc:
        raise ResumeError(f"cannot resume {run_dir}: its {rundir.FINAL_STATE_FILE}, {rundir.SUMMARY_FILE} or "
                          f"{rundir.CONFIG_FILE} is unreadable ({exc}).") from None
    pid = rundir.live_pid(previous)
    if pid is not None:
        raise ResumeError(f"cannot resume {run_dir}: it is still running (process {pid}); stop it first (Ctrl-C or "
                          "SIGTERM saves its state) or wait for it to end.")
    if previous.get("status") == "running":
        previous = _as_killed(previous)
    if previous.get("status") == "failed" and not changes:
        raise ResumeError(f"cannot resume {run_dir}: that run failed ({previous.get('message', '')}); unchanged, "
                          "its state would fail again. Continue it with a change (--set KEY=VALUE, e.g. "
                          "scene.domain.remove_outside=true) or start it anew with 'mpsframe run'.")
    return ResumePoint(run_dir, t, step, arrays, previous, tuple(changes), config if isinstance(config, dict) else None)


# What built the saved particles, lays out a recorded series (the gauges' columns, a
# window's width) or places the state at t (a gate's lift, an inflow's travel, both
# functions of t from the start): a resumed run keeps these as the stopped run had them.
# Inside them, the guard a failed run is continued with and what only the report reads.
KEPT_ON_RESUME = ("scene", "numerics.l0", "numerics.wall_layers", "numerics.dummy_layers")
FREE_ON_RESUME = ("scene.domain.remove_outside", "scene.gauges.*.reference", "scene.gauges.*.velocity_reference",
                  "scene.gauges.*.bed", "scene.probes.*.reference")


def check_scene_kept(point: ResumePoint, config: dict[str, Any]) -> None:
    """ResumeError (one paragraph) where ``config``, the resolved config a resumed run
    would run with, changes a key of KEPT_ON_RESUME from the stopped run's.  Checked
    before anything is built.  A key the stopped run's file lacks (written by an older
    mpsframe) is not compared; the walls are still compared after the build (restore)."""
    if point.config is None:
        return
    for kept in KEPT_ON_RESUME:
        saved, new = _at(point.config, kept), _at(config, kept)
        if saved is None:
            continue
        for changed in _differences(saved, new, kept):
            if not _is_free(changed):
                _refuse_change(point, config, changed)


def _refuse_change(point: ResumePoint, config: dict[str, Any], changed: str) -> None:
    """ResumeError for the kept key ``changed`` (a dotted path), unless it is an inflow's
    rate that agrees with the stopped run's up to its time."""
    by = next((c for c in point.changes if override_reaches(c, changed)), None)
    rate = _RATE_KEY.fullmatch(changed)
    if rate is not None:
        differs = _inflow_rate_change(point, config, int(rate.group(1)))
        if differs is None:
            return
        raise ResumeError(
            f"cannot resume {point.run_dir}: {f'--set {by}' if by else 'its config'} changes the rate of "
            f"scene.inflows.{rate.group(1)} before the stopped run's time t = {point.t:g} s ({differs}). Its "
            "buffer stands where the rate fed it up to then, so a resumed run may change a discharge hydrograph "
            "only after that time, keeping its points before it (a constant discharge: add [t, Q] points that "
            "hold it to then); start a new run ('mpsframe run') to change the rate from the start.")
    raise ResumeError(
        f"cannot resume {point.run_dir}: {f'--set {by}' if by else 'its config'} changes {changed}, which a "
        "resumed run keeps: the saved particles were built from the scene, numerics.l0, wall_layers and "
        "dummy_layers, and the recorded series are laid out by the scene's sites. It may change the stages, "
        "physics, run, outputs and report keys, scene.domain.remove_outside, the gauges' and probes' "
        "reference data and an inflow's discharge after the stopped run's time; start a new run "
        "('mpsframe run') to change the scene.")


# an inflow's rate: may change past the resumed time (the buffer's travel is its integral up to then)
_RATE_KEY = re.compile(r"scene\.inflows\.(\d+)\.(?:discharge|velocity)(?:\.\d+)?")


def _inflow_rate_change(point: ResumePoint, config: dict[str, Any], k: int) -> str | None:
    """Where inflow ``k`` of ``config`` feeds at another rate than the stopped run's did
    before its time (``t = .. s: Q against Q``), or None where the two agree up to it."""
    try:
        saved, new = (Inflow.model_validate(c["scene"]["inflows"][k]) for c in (point.config, config))
    except (ValidationError, KeyError, IndexError, TypeError):  # a config of an older mpsframe
        return "its inflow no longer reads as one"
    t = saved.first_rate_difference(new, point.t)
    if t is None:
        return None
    unit = "m/s" if saved.velocity is not None else "m^3/s" if len(saved.min) == 2 else "m^2/s"
    return (f"{saved.name!r} fed {saved.rate_at(t, 1.0):g} {unit} at t = {t:g} s in the stopped run, in this one "
            f"{new.rate_at(t, 1.0):g}" + ("" if (saved.velocity is None) == (new.velocity is None)
                                          else ", one by velocity and the other by discharge"))


def _at(data: Any, dotted: str) -> Any:
    for key in dotted.split("."):
        data = data.get(key) if isinstance(data, dict) else None
    return data


def _differences(saved: Any, new: Any, path: str):
    """Dotted paths (``scene.fluid.0.max``, as --set writes them) where ``new`` differs
    from ``saved``; keys only ``new`` has are defaults that ``saved`` predates."""
    if isinstance(saved, dict) and isinstance(new, dict):
        for key, value in saved.items():
            yield from _differences(value, new.get(key), f"{path}.{key}")
    elif (isinstance(saved, list) and isinstance(new, list) and len(saved) == len(new)
          and any(isinstance(item, (dict, list)) for item in saved)):  # a vector is one value
        for k, (a, b) in enumerate(zip(saved, new)):
            yield from _differences(a, b, f"{path}.{k}")
    elif saved != new:
        yield path


def _is_free(path: str) -> bool:
    general = re.sub(r"\.\d+(?=\.|$)", ".*", path)
    return any(general == free or general.startswith(free + ".") for free in FREE_ON_RESUME)


def _as_killed(previous: dict[str, Any]) -> dict[str, Any]:
    """The summary of a run that ended without writing its end (killed): said so in it and
    in its last segment, which the continued run's summary keeps."""
    segments = [dict(sg) for sg in previous.get("segments") or []]
    if segments:
        segments[-1]["status"] = "killed"
    return {**previous, "status": "killed", "stop_reason": "killed", "segments": segments or previous.get("segments")}


def restore(sim: Simulation, point: ResumePoint) -> None:
    """Put the saved particles into a freshly built ``sim`` (same walls, same order).

    An inflow's buffer is taken from the saved state as it stood (its particles are
    numbered in the saved ``inflow``); only the fixed walls are compared with the
    rebuilt ones."""
    st = sim.state
    n, dim = point.arrays["type"].shape[0], st.dim
    saved_type = point.arrays["type"].astype(np.int8)
    built_buffer = st["inflow"] > 0 if "inflow" in st else np.zeros(st.n, bool)
    saved_buffer = point.arrays["inflow"] > 0 if "inflow" in point.arrays else np.zeros(n, bool)
    if built_buffer.any() and "inflow" not in point.arrays:
        raise ResumeError(f"cannot resume {point.run_dir}: its config has inflows and its saved state does not "
                          "number their buffers (was it written by an older mpsframe, or the config edited?).")
    built_walls = (st["type"] != 0) & ~built_buffer
    saved_walls = (saved_type != 0) & ~saved_buffer
    expected = st["x"].copy()  # the walls where they stand at the saved time: gates have risen
    for k, gate in enumerate(sim.res.config.scene.gates):
        expected[st["gate"] == k + 1, -1] += gate.rise_at(point.t)
    same = (int(built_walls.sum()) == int(saved_walls.sum())
            and np.array_equal(st["type"][built_walls], saved_type[saved_walls])
            and np.allclose(expected[built_walls], point.arrays["x"][saved_walls], rtol=0.0, atol=1e-9))
    if not same:
        raise ResumeError(
            f"cannot resume {point.run_dir}: the walls its config builds ({int(built_walls.sum())} particles) "
            f"are not the walls of its saved state ({int(saved_walls.sum())}); was config.resolved.yaml "
            "edited, or did --set change the geometry or l0? A resumed run may change its stages, physics and "
            "run keys, not what builds its particles.")
    arrays = {}
    for name, built in st.arrays.items():
        a = allocate(name, n, dim)
        a[saved_walls] = built[built_walls]  # wall normals and depths come from the geometry
        arrays[name] = a
    arrays["type"] = saved_type
    for name in ("x", "v", "p"):
        arrays[name] = np.ascontiguousarray(point.arrays[name], dtype=np.float64)
    saved_travel = point.previous.get("inflow_travel_m") or {}
    sim.travel = {b.name: float(saved_travel[b.name]) if b.name in saved_travel
                  else travelled_by(f, b, point.t)  # a run saved before the travel was recorded
                  for f, b in zip(sim.res.config.scene.inflows, sim.particles.inflows)}
    if saved_buffer.any():
        number = point.arrays["inflow"].astype(np.int16)
        arrays["inflow"] = number
        for b in sim.particles.inflows:  # normals and depths from where it stands
            own = number == b.number
            arrays["normal"][own] = b.normal
            k = b.layer_of(b.sign * arrays["x"][own, b.axis], sim.travel[b.name])
            arrays["depth"][own] = b.layer_depth(k)
    st.arrays.clear()
    st.arrays.update(arrays)
    st.generation += 1
    sim.t, sim.step_index = point.t, point.step
    sim.removed = int(point.previous.get("removed_particles", 0) or 0)
    sim.injected = int(point.previous.get("injected_particles", 0) or 0)
    saved_counts = point.previous.get("inflow_particles")
    sim.entered = ({k: int(v) for k, v in saved_counts.items()} if saved_counts is not None
                   else entered_by_layers(sim))  # a run saved before the per-inflow count
    sim.entry_rows.update({k: (int(v[0]), int(v[1])) for k, v in (point.previous.get("inflow_entry_rows") or {}).items()})
    sim.backflow.update({k: int(v) for k, v in (point.previous.get("inflow_backflow") or {}).items()})
    sim.skin_rebuilds = int(point.previous.get("skin_rebuilds", 0) or 0)
    sim.timers.update(point.previous.get("phase_time_s") or {})
    sim.solver_stats = SolverStats.from_dict(point.previous.get("solver") or {})

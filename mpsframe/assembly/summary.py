"""summary.json: what a run (and each of its resumed segments) did and what it cost —
counts, steps, wall and startup times (s), phase times, solver iterations, sinks, memory."""
from __future__ import annotations

import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mpsframe.assembly.pipeline import Simulation, StepFailure
from mpsframe.assembly.resolve import Resolved

if TYPE_CHECKING:
    from mpsframe.assembly.outputs import Outputs


def process_age_s() -> float | None:
    """Seconds since this process started (Linux /proc), or None where unknown."""
    try:
        start_ticks = int(open("/proc/self/stat").read().rsplit(")", 1)[1].split()[19])
        uptime = float(open("/proc/uptime").read().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return None


def machine_info() -> dict[str, Any]:
    """Where the run ran; ``numba_threads`` because the speed, and a dam break's last
    digits, depend on it (NUMBA_NUM_THREADS; docs/performance.md)."""
    import numba

    return {"cpu_count": os.cpu_count(), "numba_threads": numba.get_num_threads(), "platform": platform.platform(),
            "python": platform.python_version(), "numba": numba.__version__, "numpy": np.__version__}


def peak_memory_mib() -> float | None:
    """The largest resident set this process has had (MiB): particles, lists, the PPE
    and its solver, plus Python, numba and the imported libraries; None where the
    platform does not say."""
    try:
        import resource
    except ImportError:  # not on Windows
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0) if sys.platform == "darwin" else peak / 1024.0  # bytes there, KiB on Linux


def failure_message(sim: Simulation, exc: StepFailure) -> str:
    """'the run stopped at step 1234 (t = 2.466 s) in phase 'solver' (stage 'cg'): ...'"""
    stage = sim.res.stages.get(exc.phase)
    which = f" (stage '{stage.name}')" if stage is not None else ""
    return (f"the run stopped at step {sim.step_index + 1} (t = {sim.t:.6g} s, dt = {sim.dt:.3g} s) "
            f"in phase '{exc.phase}'{which}: {exc}")
@dataclass
class RunClock:
    call: float  # perf_counter at run_simulation()
    age_at_call: float | None  # process age then (s), None if unknown
    first_step_begin: float | None = None
    first_step_end: float | None = None
    # seconds per phase in this segment's first step, which compiles the numba kernels or
    # loads their cache: the summary keeps it apart from the phases' running cost
    first_step_phases: dict[str, float] | None = None
    loop_end: float | None = None
    steps_before: int = 0  # steps of the earlier segments of a resumed run
    previous: dict[str, Any] | None = None  # the summary those segments left
    changes: tuple[str, ...] = ()  # --set overrides of this resumed segment
    # whether a helper process compiled ahead of this segment and how it ended (assembly/compile_ahead.py)
    compile_ahead: dict[str, Any] | None = None



def make_summary(status: str, message: str, res: Resolved, sim: Simulation | None, clock: RunClock,
                 outputs: Outputs | None, run_dir: Path, stop_reason: str) -> dict[str, Any]:
    """The content of summary.json."""
    cfg = res.config
    now = time.perf_counter()
    base = clock.age_at_call if clock.age_at_call is not None else 0.0
    startup = (base + clock.first_step_begin - clock.call) if clock.first_step_begin else None
    first = (clock.first_step_end - clock.first_step_begin) if clock.first_step_end else None
    loop_wall = ((clock.loop_end or now) - clock.first_step_begin) if clock.first_step_begin else 0.0
    steps = sim.step_index if sim else clock.steps_before
    # rates of this segment without its first step, which compiles or loads the numba cache
    warm_wall = ((clock.loop_end or now) - clock.first_step_end) if clock.first_step_end else 0.0
    warm_steps = max(steps - clock.steps_before - 1, 0)
    rate = warm_steps / warm_wall if warm_wall > 0 and warm_steps else None  # steps/s
    wall = base + now - clock.call
    segment = {"t_from": clock.previous["t_reached"] if clock.previous else cfg.run.start_time,
               "t_to": sim.t if sim else None, "steps": steps - clock.steps_before, "wall_time_s": wall,
               "steps_per_s": rate, "first_step_s": first, "status": status,
               "dt_min_s": sim.dt_min if sim and sim.dt_max > 0 else None,
               "dt_max_s": sim.dt_max if sim and sim.dt_max > 0 else None,
               "peak_memory_mib": peak_memory_mib()}
    if clock.changes:
        segment["changes"] = list(clock.changes)
    if clock.compile_ahead is not None:
        segment["compile_ahead"] = dict(clock.compile_ahead)
    earlier = list(earlier_segments(clock.previous)) if clock.previous else []
    n = sim.state.n if sim else 0
    counts = sim.particles.counts() if sim else {}
    phase = dict(sim.timers) if sim else {}
    first_phases = dict((clock.previous or {}).get("first_step_phase_s") or {})
    for name, sec in (clock.first_step_phases or {}).items():
        first_phases[name] = first_phases.get(name, 0.0) + sec
    return {
        "status": status,
        "message": message,
        "stop_reason": stop_reason,
        "run_dir": str(run_dir),
        "scene": cfg.scene.name,
        "start_time": cfg.run.start_time,
        "end_time": cfg.run.end_time,
        "t_reached": sim.t if sim else cfg.run.start_time,
        "steps": steps,
        "wall_time_s": wall + sum(sg["wall_time_s"] or 0.0 for sg in earlier),
        "startup_s": startup,
        "startup_from": "process start" if clock.age_at_call is not None else "run_simulation() call",
        "first_step_s": first,
        "compile_time_s": sim.compile_time_s if sim else None,
        # over all segments, as the phase times are
        "loop_wall_s": loop_wall + float((clock.previous or {}).get("loop_wall_s") or 0.0),
        # as built; "inflow_buffer" only when the scene has inflows
        "particles": {**{k: counts.get(k, 0) for k in ("fluid", "wall", "dummy")},
                      **{k: counts[k] for k in ("inflow_buffer",) if k in counts}},
        "particles_total": n,
        "removed_particles": sim.removed if sim else 0,
        "injected_particles": sim.injected if sim else 0,
        # per inflow: the particles that entered through it
        "inflow_particles": ({name: sim.entered.get(name, 0) for name in (f.name for f in cfg.scene.inflows)}
                             if sim else {}),
        # per inflow: the distance (m) its buffer has travelled, where a resumed run puts it back
        "inflow_travel_m": dict(sim.travel) if sim else {},
        # per critical inflow: the fewest and most of its face's rows its layers entered through
        "inflow_entry_rows": {k: list(v) for k, v in sim.entry_rows.items()} if sim else {},
        # per inflow: the most fluid particles seen behind its face (0: none ran back)
        "inflow_backflow": ({name: sim.backflow.get(name, 0) for name in (f.name for f in cfg.scene.inflows)}
                            if sim else {}),
        # steps whose neighbour list fell back to the common skin (pipeline.list_valid_here)
        "skin_rebuilds": sim.skin_rebuilds if sim else 0,
        "steps_per_s": rate,
        "dt_s": _dt_range(earlier + [segment]),
        "particle_steps_per_s": n * rate if rate is not None else None,
        "phase_time_s": phase,
        # the part of phase_time_s spent in the first step of each segment (compiling)
        "first_step_phase_s": first_phases,
        # the largest of the segments': each is its own process
        "peak_memory_mib": _largest(sg.get("peak_memory_mib") for sg in earlier + [segment]),
        "output_prepare_s": outputs.prepare_s if outputs else 0.0,
        "solver": sim.solver_stats.as_dict() if sim else {},
        "sinks": outputs.stats() if outputs else {},
        "stages": {kind: st.name for kind, st in res.stages.items()},
        "machine": machine_info(),
        "pid": os.getpid(),  # of the process that wrote it: a "running" run is refused by resume while it lives
        "segments": earlier + [segment],
    }


def _largest(values) -> float | None:
    known = [v for v in values if v is not None]
    return max(known) if known else None


def _dt_range(segments: list[dict[str, Any]]) -> dict[str, float | None]:
    """The shortest and longest step (s) over the segments that recorded them."""
    lo = [sg["dt_min_s"] for sg in segments if sg.get("dt_min_s") is not None]
    hi = [sg["dt_max_s"] for sg in segments if sg.get("dt_max_s") is not None]
    return {"min": min(lo) if lo else None, "max": max(hi) if hi else None}


def earlier_segments(previous: dict[str, Any]) -> list[dict[str, Any]]:
    """The segments a stopped run's summary records (one for a run never resumed)."""
    if previous.get("segments"):
        return previous["segments"]
    return [{"t_from": previous.get("start_time"), "t_to": previous.get("t_reached"), "steps": previous.get("steps"),
             "wall_time_s": previous.get("wall_time_s"), "steps_per_s": previous.get("steps_per_s"),
             "status": previous.get("status")}]

"""The time loop: step a simulation, feed the sinks on their schedules, record the run.

``run_simulation(res, run_dir)`` writes config.resolved.yaml, builds the simulation,
opens every sink behind its own :class:`SinkHost` thread, steps until ``run.end_time``
(or ``run.max_steps``, or a stop request from a signal), then hands every sink a last
frame at the final time, writes final_state.npz and summary.json, and returns the
summary (see :func:`make_summary` for its keys; files in :mod:`.rundir`).

Frames are built only when some sink is due, with only the fields the due sinks want
(DESIGN §5); the gauge depths are measured only then.  Time-interval schedules shorten
dt so the run lands exactly on their times; a schedule that falls due less than half a
step after another is written with it, so no step is a sliver.  A :class:`StepFailure`
ends the run with status "failed" after everything computed so far is written.
"""
from __future__ import annotations

import math
import os
import platform
import signal
import sys
import textwrap
import threading
import time
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Callable

import numpy as np

from mpsframe.assembly import rundir
from mpsframe.assembly.inspect import memory_for_this_run_mib, memory_warning
from mpsframe.assembly.pipeline import Simulation, StepFailure, build_simulation
from mpsframe.assembly.resolve import Resolved
from mpsframe.assembly.resume import ResumePoint, restore
from mpsframe.config import ConfigError
from mpsframe.sinks.base import Frame, RunInfo, ScheduleClock, SinkHost, freeze
from mpsframe.sinks.gauges_csv import GaugesCsv, GaugesCsvParams

STATUS_EVERY_S = 10.0  # wall seconds between status lines / summary.json refreshes
RECENT_S = 60.0  # wall seconds over which the status line's current rate is taken


# -- stop requests (signals) ----------------------------------------------------------------
@dataclass
class StopRequest:
    """Set by a signal handler (or a test); the loop finishes its step and stops."""

    signum: int | None = None
    _event: threading.Event = field(default_factory=threading.Event)

    def set(self, signum: int | None = None) -> None:
        if not self._event.is_set():
            self.signum = signum
        self._event.set()

    def is_set(self) -> bool:
        return self._event.is_set()


@contextmanager
def handle_signals(stop: StopRequest, signums=(signal.SIGINT, signal.SIGTERM)):
    """SIGINT/SIGTERM set ``stop``; a second one raises KeyboardInterrupt (hard stop).

    Only the main thread may install handlers; elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, frame):
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set(signum)
        print(f"\nmpsframe: {signal.Signals(signum).name} received: finishing the current step "
              "and closing the outputs (send it again to abort at once).", file=sys.stderr, flush=True)

    previous = {s: signal.signal(s, handler) for s in signums}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


# -- checks that need no run directory -----------------------------------------------------
def load_gauge_references(res: Resolved) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Measured series named by ``scene.gauges[*].reference``; ConfigError if unknown."""
    from mpsframe.references import load_gauge_reference

    refs = {}
    for k, g in enumerate(res.config.scene.gauges):
        if g.reference:
            try:
                refs[g.name] = load_gauge_reference(g.reference)
            except (ValueError, OSError, KeyError) as exc:
                raise ConfigError(f"invalid config: scene.gauges.{k}.reference: {exc}.") from None
    return refs


def check_report_references(res: Resolved) -> None:
    """ConfigError unless ``report.clock_gauge`` (if set) is a gauge with a measured
    reference, and ``report.front`` (if set) names a packaged front (and height, if any)
    and the scene is one it can score: a 2D column, one fluid box
    (mpsframe/report/front.py)."""
    from mpsframe.references import list_references

    clock = res.config.report.clock_gauge
    referenced = [g.name for g in res.config.scene.gauges if g.reference]
    if clock is not None and clock not in referenced:
        raise ConfigError(f"invalid config: report.clock_gauge: {clock!r} is not a gauge with a measured reference; "
                          f"gauges with one: {', '.join(referenced) or 'none'}.")
    front = res.config.report.front
    if front is None:
        return
    valid = list_references("front")
    if front.reference not in valid:
        raise ConfigError(f"invalid config: report.front.reference: unknown front {front.reference!r}; "
                          f"valid: {', '.join(valid)}.")
    heights = list_references("height")
    if front.height_reference is not None and front.height_reference not in heights:
        raise ConfigError(f"invalid config: report.front.height_reference: unknown back-wall height "
                          f"{front.height_reference!r}; valid: {', '.join(heights)}.")
    scene = res.config.scene
    if scene.dimension != 2 or len(scene.fluid) != 1:
        raise ConfigError(f"invalid config: report.front: the surge front is scored for a 2D scene with one fluid "
                          f"column; this scene is {scene.dimension}D with {len(scene.fluid)} fluid boxes.")


def check_sinks_available(res: Resolved) -> None:
    """Raise SinkUnavailable (with install advice) for a sink whose dependency is missing."""
    for sink in res.sinks:
        type(sink).check_available()


def process_age_s() -> float | None:
    """Seconds since this process started (Linux /proc), or None where unknown."""
    try:
        start_ticks = int(open("/proc/self/stat").read().rsplit(")", 1)[1].split()[19])
        uptime = float(open("/proc/uptime").read().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return None


# -- progress ----------------------------------------------------------------------------------
def _rate(steps_per_s: float) -> str:
    """One decimal from 1 step/s up, two significant digits below (a 3D run at the paper's
    l0 makes 0.2-0.34 steps/s, which one decimal cannot tell apart)."""
    return f"{steps_per_s:.1f}" if not steps_per_s < 1.0 else f"{steps_per_s:.2g}"


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """tqdm bar over simulated time on a TTY, else a status line every ~10 s of wall time."""

    def __init__(self, t0: float, t1: float, bar: bool, stream=None):
        self.t0, self.t1 = t0, t1
        self.stream = stream or sys.stderr
        self.bar = None
        self.wall0 = time.perf_counter()
        self._last_line = self.wall0
        self._last_post = 0.0
        self._shown = t0
        self._t_rate, self._steps_rate = t0, 0
        self._last: tuple[float, int] | None = None
        self._recent: deque[tuple[float, int]] = deque()  # (wall s, steps) of recent status lines
        if bar:
            from tqdm import tqdm

            self.bar = tqdm(total=t1 - t0, file=self.stream, unit="s", unit_scale=False, dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| t={n:.4f}/{total:.4f} s [{elapsed}<{remaining}{postfix}]")

    def start(self, t: float, steps: int) -> None:
        """Measure rates from here (call after the first step, which compiles)."""
        self.wall0 = self._last_line = time.perf_counter()
        self._t_rate, self._steps_rate = t, steps
        self._recent = deque([(self.wall0, steps)])

    def rates(self, t: float, steps: int) -> tuple[float, float]:
        """(steps per wall second, estimated wall seconds left)."""
        el = max(time.perf_counter() - self.wall0, 1e-9)
        sim_rate = (t - self._t_rate) / el
        eta = (self.t1 - t) / sim_rate if sim_rate > 0 else math.inf
        return (steps - self._steps_rate) / el, eta

    def recent_rate(self, now: float, steps: int) -> tuple[float, float]:
        """(steps per wall second over about the last RECENT_S, the seconds it spans):
        the average since the start hides a run that has sped up or slowed down."""
        self._recent.append((now, steps))
        while len(self._recent) > 2 and now - self._recent[1][0] >= RECENT_S:
            self._recent.popleft()
        w0, s0 = self._recent[0]
        span = now - w0
        return ((steps - s0) / span if span > 0 else math.nan), span

    def update(self, t: float, steps: int) -> bool:
        """Advance; True when a status line was due (the caller may refresh files)."""
        now = time.perf_counter()
        self._last = (t, steps)
        if self.bar is not None:
            if now - self._last_post > 0.5:
                self._last_post = now
                self.bar.set_postfix_str(self._postfix(t, steps), refresh=False)
            self.bar.update(min(t, self.t1) - self._shown)
            self._shown = min(t, self.t1)
        if now - self._last_line >= STATUS_EVERY_S:
            self._last_line = now
            if self.bar is None:
                sps, eta = self.rates(t, steps)
                recent, span = self.recent_rate(now, steps)
                frac = (t - self.t0) / (self.t1 - self.t0)
                now_part = f" ({_rate(recent)} in the last {span:.0f} s)" if now - self.wall0 > 1.5 * span else ""
                print(f"mpsframe: t = {t:.4f} of {self.t1:.4f} s ({100 * frac:.1f}%), step {steps}, "
                      f"{_rate(sps)} steps/s{now_part}, ETA {_hms(eta)}", file=self.stream, flush=True)
            return True
        return False

    def _postfix(self, t: float, steps: int) -> str:
        sps = self.rates(t, steps)[0] if steps > self._steps_rate else math.nan
        return f"step {steps}, {_rate(sps)} steps/s"

    def close(self) -> None:
        if self.bar is not None:
            if self._last is not None:
                self.bar.set_postfix_str(self._postfix(*self._last), refresh=True)
            self.bar.close()
            self.bar = None


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


# -- outputs -------------------------------------------------------------------------------------
class Outputs:
    """The sink hosts of a run and the frames handed to them."""

    def __init__(self, sim: Simulation, res: Resolved):
        cfg = res.config
        self.sim = sim
        sinks = list(res.sinks)
        if cfg.scene.gauges and not any(s.name == GaugesCsv.name for s in sinks):
            sinks.insert(0, GaugesCsv(GaugesCsvParams(every_s=cfg.run.gauge_interval)))
        self.hosts = [SinkHost(s, ScheduleClock(s.params, default_every_s=cfg.run.gauge_interval)) for s in sinks]
        self.wanted = [frozenset(s.fields_wanted()) for s in sinks]
        self.last_step = [-1] * len(sinks)
        self.labels = _unique_labels([s.name for s in sinks])
        self.opened: list[SinkHost] = []
        self.prepare_s = 0.0  # solver-thread time spent measuring gauges and copying fields
        g = cfg.scene.gauges
        d = cfg.scene.dimension
        self.gauge_xy = np.array([gg.position for gg in g], dtype=np.float64).reshape(len(g), d - 1)
        self.half_width = cfg.scene.gauge_window * cfg.numerics.l0
        self.depths = np.zeros(len(g))

    def open(self, info: RunInfo) -> None:
        for host in self.hosts:
            try:
                host.open(info)
            except Exception as exc:
                raise OutputFailure(f"output '{host.sink.name}' failed to open: {type(exc).__name__}: {exc}") from exc
            self.opened.append(host)

    def next_time(self) -> float:
        return min((h.clock.next_time() for h in self.hosts), default=math.inf)

    def skip_until(self, t: float, step: int) -> None:
        """Schedules continue after a frame at ``t`` (s), ``step`` already written."""
        for k, host in enumerate(self.hosts):
            host.clock.start_after(t)
            self.last_step[k] = step

    def emit(self, wall: float, final: bool = False) -> None:
        """Hand a frame to every due sink (``final``: every sink not given this step yet)."""
        sim = self.sim
        step = sim.step_index
        if final:
            due = [k for k in range(len(self.hosts)) if self.last_step[k] != step]
        else:
            # a schedule due less than half the last step from now is written now:
            # landing on it would take a sliver of a step, which the mixed source
            # (eq. 13) turns into a velocity kick (see Simulation.choose_dt)
            eps = max(1e-9, 0.5 * (1.0 - 1e-6) * sim.dt)
            due = [k for k, h in enumerate(self.hosts) if h.clock.due(sim.t, step, wall, eps)]
        if not due:
            return
        t0 = time.perf_counter()
        need = frozenset().union(*(self.wanted[k] for k in due))
        arrays = {name: sim.state[name] for name in need if name != "gauges" and name in sim.state}
        if "gauges" in need:
            from mpsframe.core.gauges import measure_depths

            st = sim.state
            measure_depths(st["x"], st["type"], self.gauge_xy, self.half_width, self.sim.ctx.l0, self.depths)
            arrays["gauges"] = self.depths
        frozen = freeze(arrays)
        self.prepare_s += time.perf_counter() - t0
        for k in due:
            fields = MappingProxyType({n: frozen[n] for n in self.wanted[k] if n in frozen})
            try:
                self.hosts[k].submit(Frame(t=float(sim.t), step=step, fields=fields))
            except Exception as exc:
                raise OutputFailure(str(exc)) from exc
            self.last_step[k] = step

    def close(self, summary: dict) -> list[str]:
        """Close every opened sink (even after a failure); returns the error messages."""
        errors = []
        for host in self.opened:
            try:
                host.close(summary)
            except Exception as exc:
                errors.append(f"output '{host.sink.name}' failed while closing: {exc}")
        return errors

    def stats(self) -> dict[str, dict]:
        out = {}
        for label, host in zip(self.labels, self.hosts):
            try:
                files = host.sink.describe_outputs()
            except Exception:
                files = []
            out[label] = {"type": host.sink.name, "written": host.written, "dropped": host.dropped,
                          "write_time_s": host.write_time_s, "outputs": list(files)}
        return out


class OutputFailure(RuntimeError):
    """A sink failed while the run was going; the run stops with status 'failed'."""


def _unique_labels(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n}#{seen[n]}")
    return out


# -- the summary -------------------------------------------------------------------------------------
def machine_info() -> dict[str, Any]:
    import numba

    return {"cpu_count": os.cpu_count(), "platform": platform.platform(),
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
class _Clock:
    call: float  # perf_counter at run_simulation()
    age_at_call: float | None  # process age then (s), None if unknown
    first_step_begin: float | None = None
    first_step_end: float | None = None
    loop_end: float | None = None
    steps_before: int = 0  # steps of the earlier segments of a resumed run
    previous: dict[str, Any] | None = None  # the summary those segments left
    changes: tuple[str, ...] = ()  # --set overrides of this resumed segment


def make_summary(status: str, message: str, res: Resolved, sim: Simulation | None, clock: _Clock,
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
               "steps_per_s": rate, "status": status,
               "dt_min_s": sim.dt_min if sim and sim.dt_max > 0 else None,
               "dt_max_s": sim.dt_max if sim and sim.dt_max > 0 else None,
               "peak_memory_mib": peak_memory_mib()}
    if clock.changes:
        segment["changes"] = list(clock.changes)
    earlier = list(earlier_segments(clock.previous)) if clock.previous else []
    n = sim.state.n if sim else 0
    counts = sim.particles.counts() if sim else {}
    phase = dict(sim.timers) if sim else {}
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
        "particles": {k: counts.get(k, 0) for k in ("fluid", "wall", "dummy")},
        "particles_total": n,
        "removed_particles": sim.removed if sim else 0,
        # steps whose neighbour list fell back to the common skin (pipeline.list_valid_here)
        "skin_rebuilds": sim.skin_rebuilds if sim else 0,
        "steps_per_s": rate,
        "dt_s": _dt_range(earlier + [segment]),
        "particle_steps_per_s": n * rate if rate is not None else None,
        "phase_time_s": phase,
        # the largest of the segments': each is its own process
        "peak_memory_mib": _largest(sg.get("peak_memory_mib") for sg in earlier + [segment]),
        "output_prepare_s": outputs.prepare_s if outputs else 0.0,
        "solver": sim.solver_stats.as_dict() if sim else {},
        "sinks": outputs.stats() if outputs else {},
        "stages": {kind: st.name for kind, st in res.stages.items()},
        "machine": machine_info(),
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


def interrupted(exc: BaseException) -> bool:
    """True for a KeyboardInterrupt, also one that numba's compiled code handed back
    wrapped in another exception (a SystemError whose cause it is)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


@dataclass
class StepStart:
    """What a step changes, saved before it is taken, so that an interrupt in the middle
    of the step leaves the last completed step as the final state.  The other fields are
    recomputed every step or never change; removing particles through an open boundary
    replaces the arrays, so the array table itself is kept too."""

    arrays: dict[str, np.ndarray]
    saved: dict[str, np.ndarray]
    removed: int
    t: float
    step_index: int

    @classmethod
    def of(cls, sim: Simulation) -> "StepStart":
        st = sim.state
        return cls(dict(st.arrays), {k: st[k].copy() for k in rundir.STATE_KEYS if k in st},
                   sim.removed, sim.t, sim.step_index)

    def restore(self, sim: Simulation) -> None:
        sim.state.arrays.clear()
        sim.state.arrays.update(self.arrays)
        sim.state.arrays.update(self.saved)
        sim.removed, sim.t, sim.step_index = self.removed, self.t, self.step_index


# -- the loop ----------------------------------------------------------------------------------------
def run_simulation(
    res: Resolved,
    run_dir: Path,
    *,
    progress: bool = True,
    max_steps: int | None = None,
    stop: StopRequest | None = None,
    gauge_references: dict | None = None,
    on_step: Callable[[Simulation], None] | None = None,
    stream=None,
    startup_from_process_start: bool = False,
    resume: ResumePoint | None = None,
) -> dict[str, Any]:
    """Run ``res`` into the existing directory ``run_dir``; returns the summary.

    ``progress``: allow a tqdm bar (only on a TTY and with ``run.progress``); ``max_steps``
    overrides ``run.max_steps``; ``stop`` is polled between steps; ``on_step(sim)`` is
    called after every step (tests); ``startup_from_process_start`` counts startup_s and
    wall_time_s from the process start (the CLI) instead of from this call.  A
    StepFailure or a failing sink gives status "failed"; other exceptions are re-raised
    after the summary is written.  ``resume``: continue that stopped run's state in its
    own ``run_dir`` (the sinks append; the summary adds a segment).
    """
    clock = _Clock(time.perf_counter(), process_age_s() if startup_from_process_start else None)
    if resume is not None:
        clock.steps_before, clock.previous, clock.changes = resume.step, resume.previous, resume.changes
    stream = stream or sys.stderr
    run_dir = Path(run_dir)
    cfg = res.config
    stop = stop or StopRequest()
    max_steps = max_steps if max_steps is not None else cfg.run.max_steps
    t_end = cfg.run.end_time
    eps = 1e-9 * max(1.0, abs(t_end))
    if gauge_references is None:
        gauge_references = load_gauge_references(res)
    sim: Simulation | None = None
    if resume is not None:  # a state that does not fit is refused before any file changes
        sim = build_simulation(res)
        restore(sim, resume)
    rundir.write_config(run_dir, res.to_yaml())

    outputs: Outputs | None = None
    status, message, reason = "failed", "", "error"
    bar = None
    pending: BaseException | None = None
    step_start: StepStart | None = None  # the state before the step being taken
    try:
        if sim is None:
            sim = build_simulation(res)
        warning = memory_warning(sim, memory_for_this_run_mib())  # before the step allocates its lists and PPE
        if warning:
            print(textwrap.fill("mpsframe: note: " + warning, width=100, break_long_words=False), file=stream,
                  flush=True)
        outputs = Outputs(sim, res)
        counts = sim.particles.counts()
        outputs.open(RunInfo(
            run_dir=run_dir, dim=cfg.scene.dimension, n_particles=sim.state.n, particle_counts=counts,
            gauge_names=tuple(g.name for g in cfg.scene.gauges),
            gauge_positions=tuple(tuple(g.position) for g in cfg.scene.gauges),
            config=res.as_dict(), gauge_references=gauge_references, end_time=t_end,
            resumed_at=resume.t if resume else None, segment=len(earlier_segments(resume.previous)) if resume else 0,
        ))
        rundir.write_summary(run_dir, make_summary("running", "", res, sim, clock, outputs, run_dir, "running"))
        if resume is None:
            outputs.emit(time.perf_counter())  # the first frame, at start_time
        else:  # the frame at the saved state was the stopped run's last one
            outputs.skip_until(sim.t, sim.step_index)
        bar = Progress(sim.t, t_end, progress and cfg.run.progress and _isatty(stream), stream)
        while True:
            if sim.t >= t_end - eps:
                status, reason = "completed", "end_time"
                message = f"reached end_time = {t_end:g} s"
                break
            if max_steps is not None and sim.step_index >= max_steps:
                status, reason = "stopped", "max_steps"
                message = f"stopped after max_steps = {max_steps} steps, at t = {sim.t:.6g} s of end_time = {t_end:g} s"
                break
            if stop.is_set():
                name = signal.Signals(stop.signum).name if stop.signum else "request"
                status, reason = "stopped", f"signal {name}" if stop.signum else "request"
                message = f"stopped by {name} after step {sim.step_index}, at t = {sim.t:.6g} s of end_time = {t_end:g} s"
                break
            dt = sim.choose_dt(min(t_end, outputs.next_time()), t_end)
            if clock.first_step_begin is None:
                clock.first_step_begin = time.perf_counter()
            step_start = StepStart.of(sim)
            sim.step(dt)
            step_start = None
            if clock.first_step_end is None:
                clock.first_step_end = time.perf_counter()
                bar.start(sim.t, sim.step_index)  # rates and ETA without the first (compiling) step
            wall = time.perf_counter()
            outputs.emit(wall)
            if on_step is not None:
                on_step(sim)
            if bar.update(sim.t, sim.step_index):
                rundir.write_summary(run_dir, make_summary("running", "", res, sim, clock, outputs, run_dir, "running"))
        outputs.emit(time.perf_counter(), final=True)
    except StepFailure as exc:
        status, reason, message = "failed", "step_failure", failure_message(sim, exc)
    except OutputFailure as exc:
        status, reason, message = "failed", "output_failure", str(exc)
    except BaseException as exc:  # KeyboardInterrupt (second signal) or a bug: record, then re-raise
        pending = exc
        if interrupted(exc):
            status, reason, message = "stopped", "interrupt", "aborted by an interrupt"
            if step_start is not None:  # a half-taken step is not a state to resume from
                step_start.restore(sim)
        else:
            status, reason, message = "failed", "error", f"{type(exc).__name__}: {exc}"
    finally:
        clock.loop_end = time.perf_counter()
        if bar is not None:
            bar.close()
    if sim is not None:
        rundir.write_final_state(run_dir, sim.t, sim.step_index, sim.state.arrays)
    summary = make_summary(status, message, res, sim, clock, outputs, run_dir, reason)
    if outputs is not None:
        errors = outputs.close(summary)
        if errors and status != "failed":
            status, reason, message = "failed", "output_failure", "; ".join(errors)
        elif errors:
            message += " (also: " + "; ".join(errors) + ")"
    summary = make_summary(status, message, res, sim, clock, outputs, run_dir, reason)
    rundir.write_summary(run_dir, summary)
    if pending is not None:
        raise pending
    return summary

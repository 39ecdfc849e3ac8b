"""The time loop: step a simulation, feed the sinks on their schedules, record the run.

``run_simulation(res, run_dir)`` writes config.resolved.yaml, builds the simulation,
opens every sink behind its own :class:`SinkHost` thread, steps until ``run.end_time``
(or ``run.max_steps``, or a stop request from a signal), then hands every sink a last
frame at the final time, writes final_state.npz and summary.json, and returns the
summary (its keys: :func:`.summary.make_summary`; files in :mod:`.rundir`; sinks in
:mod:`.outputs`, the status line in :mod:`.progress`, signals in :mod:`.stop`).

Frames are built only when some sink is due, with only the fields the due sinks want
(DESIGN §5); the gauge depths are measured only then.  Time-interval schedules shorten
dt so the run lands exactly on their times; a schedule that falls due less than half a
step after another is written with it, so no step is a sliver.  A :class:`StepFailure`
ends the run with status "failed" after everything computed so far is written.
"""
from __future__ import annotations

import signal
import sys
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from mpsframe.assembly import compile_ahead as compile_ahead_helper
from mpsframe.assembly import rundir
from mpsframe.assembly.memory import first_run_extra_mib, helper_fits, memory_estimate, memory_for_this_run_mib, memory_warning
from mpsframe.assembly.outputs import OutputFailure, Outputs
from mpsframe.assembly.pipeline import Simulation, StepFailure, build_simulation
from mpsframe.assembly.preflight import load_gauge_references, load_velocity_references
from mpsframe.assembly.progress import Progress, SlowStartNotice, isatty
from mpsframe.assembly.resolve import Resolved
from mpsframe.assembly.resume import ResumeError, ResumePoint, check_scene_kept, restore
from mpsframe.assembly.stop import StopRequest, interrupted
from mpsframe.assembly.summary import RunClock, earlier_segments, failure_message, make_summary, process_age_s
from mpsframe.atomic_files import os_error_reason
from mpsframe.sinks.base import RunInfo
from mpsframe.streams import ReaderTolerantStream


@dataclass
class StepStart:
    """What a step changes, saved before it is taken, so that an interrupt in the middle
    of the step leaves the last completed step as the final state.  The other fields are
    recomputed every step or never change; removing particles through an open boundary,
    or an inflow's layers entering (mpsframe/assembly/inflows.py), replaces the arrays, so
    the array table itself is kept too."""

    arrays: dict[str, np.ndarray]
    saved: dict[str, np.ndarray]
    removed: int
    injected: int
    entered: dict[str, int]
    travel: dict[str, float]
    entry_rows: dict[str, tuple[int, int]]
    t: float
    step_index: int

    @classmethod
    def of(cls, sim: Simulation) -> "StepStart":
        st = sim.state
        return cls(dict(st.arrays), {k: st[k].copy() for k in rundir.STATE_KEYS if k in st},
                   sim.removed, sim.injected, dict(sim.entered), dict(sim.travel),
                   dict(sim.entry_rows), sim.t, sim.step_index)

    def restore(self, sim: Simulation) -> None:
        sim.state.arrays.clear()
        sim.state.arrays.update(self.arrays)
        sim.state.arrays.update(self.saved)
        sim.state.generation += 1  # newer than any cached particle index: they are rebuilt
        sim.removed, sim.injected, sim.t, sim.step_index = self.removed, self.injected, self.t, self.step_index
        sim.entered, sim.travel, sim.entry_rows = dict(self.entered), dict(self.travel), dict(self.entry_rows)


def _checkpoint(sim: Simulation, res: Resolved, clock: RunClock, outputs: Outputs, run_dir: Path) -> None:
    """Save the resumable state with the summary that belongs to it, once the sinks have
    written every frame up to it: a run killed later (out of memory, a machine going
    down) is continued from here by ``mpsframe resume``, and the series it wrote after
    this state are cut back to it (sinks/base.py: open_csv_series)."""
    outputs.drain()
    summary = make_summary("running", "", res, sim, clock, outputs, run_dir, "running")
    try:
        rundir.write_final_state(run_dir, sim.t, sim.step_index, sim.state.arrays, summary)
        rundir.write_summary(run_dir, summary)
    except OSError as exc:  # a full disk: the run stops as for a sink that fails
        raise OutputFailure(f"the checkpoint at step {sim.step_index}, t = {sim.t:.6g} s could not be written: "
                            f"{os_error_reason(exc)}") from None


class RunNotStarted(rundir.RunDirError):
    """An output failed to open before the first step of a new run; no summary or state
    was written.  ``str()`` is one paragraph (the CLI removes what the run directory got)."""


def _refuse_resume(run_dir: Path, kept_config: str, exc: OutputFailure) -> None:
    """A continued run whose output fails to open has not begun: config.resolved.yaml goes
    back, summary.json and the saved state stay as the stopped run left them, and the
    files the other outputs had opened are gone (the caller removed them), so it can be
    resumed again once the output is fixed.  (The CSV series and the recordings are cut
    back to the saved state already, as the next resume would cut them.)"""
    rundir.write_config(run_dir, kept_config)
    raise ResumeError(f"cannot resume {run_dir}: {exc}. Nothing of the run was changed (its summary, saved state and "
                      "config are as they were); fix the output (--set outputs=...) and resume it again.") from None


# -- the loop ----------------------------------------------------------------------------------------
def _watch_compiles(res: Resolved, sim: Simulation, run_dir: Path, fits: bool):
    """The watch that starts the helper at the run's first compilation (or None), and
    what the summary says of it until it is stopped.  ``fits``: whether the helper fits
    in this machine's memory beside the run (memory.helper_fits)."""
    start, why_not = compile_ahead_helper.wanted(res.config.run.compile_ahead, fits)
    if not start:
        return None, {"started": False, "why_not": why_not}
    watch = compile_ahead_helper.CompileAhead(run_dir / rundir.CONFIG_FILE, res.config.numerics.l0,
                                              res.config.scene.dimension, sim.state.n)
    return watch, None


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
    compile_ahead: bool = False,
) -> dict[str, Any]:
    """Run ``res`` into the existing directory ``run_dir``; returns the summary.

    ``progress``: allow a tqdm bar (only on a TTY and with ``run.progress``); ``max_steps``
    overrides ``run.max_steps``; ``stop`` is polled between steps; ``on_step(sim)`` is
    called after every step (tests); ``startup_from_process_start`` counts startup_s and
    wall_time_s from the process start (the CLI) instead of from this call.  A
    StepFailure or a failing sink gives status "failed"; other exceptions are re-raised
    after the summary is written.  ``resume``: continue that stopped run's state in its
    own ``run_dir`` (the sinks append; the summary adds a segment).  ``compile_ahead``:
    start the helper process of :mod:`mpsframe.assembly.compile_ahead` where
    ``run.compile_ahead`` and the machine allow it (the CLI).
    """
    clock = RunClock(time.perf_counter(), process_age_s() if startup_from_process_start else None)
    if resume is not None:
        clock.steps_before, clock.previous, clock.changes = resume.step, resume.previous, resume.changes
    stream = ReaderTolerantStream(stream or sys.stderr)
    run_dir = Path(run_dir)
    cfg = res.config
    stop = stop or StopRequest()
    max_steps = max_steps if max_steps is not None else cfg.run.max_steps
    t_end = cfg.run.end_time
    eps = 1e-9 * max(1.0, abs(t_end))
    if gauge_references is None:
        gauge_references = load_gauge_references(res)
    sim: Simulation | None = None
    kept_config = None
    if resume is not None:  # a state that does not fit is refused before any file changes
        check_scene_kept(resume, res.as_dict())
        sim = build_simulation(res)
        restore(sim, resume)
        kept_config = (run_dir / rundir.CONFIG_FILE).read_text(encoding="utf-8")
    rundir.write_config(run_dir, res.to_yaml())
    # a refusal above is one paragraph; from here on a slow start says why (cancelled by the first step)
    slow_start = SlowStartNotice(stream).start()

    outputs: Outputs | None = None
    status, message, reason = "failed", "", "error"
    bar = None
    pending: BaseException | None = None
    step_start: StepStart | None = None  # the state before the step being taken
    helper: compile_ahead_helper.CompileAhead | None = None
    try:
        if sim is None:
            sim = build_simulation(res)
        mem, have = memory_estimate(sim), memory_for_this_run_mib()
        if compile_ahead:
            helper, clock.compile_ahead = _watch_compiles(res, sim, run_dir, helper_fits(sim, have, mem))
        # before the step allocates its lists and PPE; whether numba will compile is not known yet
        warning = memory_warning(sim, have, mem, first_run_extra_mib(helper is not None))
        if warning:
            print(textwrap.fill("mpsframe: note: " + warning, width=100, break_long_words=False), file=stream,
                  flush=True)
        outputs = Outputs(sim, res)
        counts = sim.particles.counts()
        info = RunInfo(
            run_dir=run_dir, dim=cfg.scene.dimension, n_particles=sim.state.n, particle_counts=counts,
            gauge_names=tuple(g.name for g in cfg.scene.gauges),
            gauge_positions=tuple(tuple(g.position) for g in cfg.scene.gauges),
            config=res.as_dict(), gauge_references=gauge_references,
            gauge_velocity_references=load_velocity_references(res) if outputs.wants_gauge_velocity() else {},
            section_names=tuple(s.name for s in cfg.scene.sections),
            probe_names=tuple(p.name for p in cfg.scene.probes),
            inflow_names=tuple(f.name for f in cfg.scene.inflows), end_time=t_end,
            resumed_at=resume.t if resume else None, segment=len(earlier_segments(resume.previous)) if resume else 0,
            stop_requested=stop.is_set,
        )
        entries_before = rundir.entries_under(run_dir) if resume is not None else set()
        try:
            outputs.open(info)
        except OutputFailure as exc:
            outputs.close(None)  # those that opened
            if resume is None:
                raise RunNotStarted(f"{exc}; the run did not start") from None
            rundir.remove_entries_since(run_dir, entries_before)  # the new segments of the sinks that opened
            _refuse_resume(run_dir, kept_config, exc)
        for host in outputs.opened:  # what a sink did to the files it found (a resume's cut), said now
            for note in host.sink.notes():
                print(textwrap.fill(f"mpsframe: {host.sink.name}: {note}", width=100, break_long_words=False),
                      file=stream, flush=True)
        rundir.write_summary(run_dir, make_summary("running", "", res, sim, clock, outputs, run_dir, "running"))
        if resume is None:
            sim.measure_start()  # n and the free surface of the first frame
            outputs.emit(time.perf_counter())  # the first frame, at start_time
        else:  # the frame at the saved state was the stopped run's last one
            outputs.skip_until(sim.t, sim.step_index)
        bar = Progress(sim.t, t_end, progress and cfg.run.progress and isatty(stream), stream)
        checkpoint_every = cfg.run.checkpoint_every_wall_s
        last_checkpoint = time.perf_counter()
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
            first_step = clock.first_step_end is None
            timers_before = dict(sim.timers) if first_step else {}
            sim.step(dt)
            step_start = None
            if first_step:
                clock.first_step_end = time.perf_counter()
                slow_start.cancel()
                if helper is not None:  # every kernel the run needs is compiled now
                    clock.compile_ahead, helper = helper.stop(), None
                clock.first_step_phases = {k: v - timers_before.get(k, 0.0) for k, v in sim.timers.items()}
                bar.start(sim.t, sim.step_index)  # rates and ETA without the first (compiling) step
            wall = time.perf_counter()
            outputs.emit(wall)
            if on_step is not None:
                on_step(sim)
            status_line = bar.update(sim.t, sim.step_index)
            if checkpoint_every is not None and wall - last_checkpoint >= checkpoint_every:
                _checkpoint(sim, res, clock, outputs, run_dir)  # writes the summary too
                last_checkpoint = time.perf_counter()
            elif status_line:
                rundir.write_summary(run_dir, make_summary("running", "", res, sim, clock, outputs, run_dir, "running"))
        outputs.emit(time.perf_counter(), final=True)
    except (ResumeError, RunNotStarted):  # refused before its first step: no record of a run is written
        raise
    except StepFailure as exc:
        status, reason, message = "failed", "step_failure", failure_message(sim, exc)
    except OutputFailure as exc:
        status, reason, message = "failed", "output_failure", str(exc)
    except OSError as exc:  # the run directory's own files (the summary of a status line): a full disk
        status, reason = "failed", "output_failure"
        after = "" if sim is None else f" after step {sim.step_index}"
        message = f"writing the run directory failed{after}: {os_error_reason(exc)}"
    except BaseException as exc:  # KeyboardInterrupt (second signal) or a bug: record, then re-raise
        pending = exc
        if interrupted(exc):
            status, reason, message = "stopped", "interrupt", "aborted by an interrupt"
            if step_start is not None:  # a half-taken step is not a state to resume from
                step_start.restore(sim)
        else:
            status, reason, message = "failed", "error", f"{type(exc).__name__}: {exc}"
    finally:
        slow_start.cancel()
        if helper is not None:
            clock.compile_ahead = helper.stop()
        clock.loop_end = time.perf_counter()
        if bar is not None:
            bar.close()
    summary = make_summary(status, message, res, sim, clock, outputs, run_dir, reason)
    errors = []
    if sim is not None:
        try:
            rundir.write_final_state(run_dir, sim.t, sim.step_index, sim.state.arrays, summary)
        except OSError as exc:  # a full disk: what the file held before (a checkpoint) stays
            errors.append(f"the state at step {sim.step_index}, t = {sim.t:.6g} s could not be saved "
                          f"({os_error_reason(exc)}); {rundir.FINAL_STATE_FILE} keeps the last checkpoint's, if one was written")
    if outputs is not None:
        errors += outputs.close(summary)
    if errors and status != "failed":
        status, reason, message = "failed", "output_failure", "; ".join(errors)
    elif errors:
        message += " (also: " + "; ".join(errors) + ")"
    summary = make_summary(status, message, res, sim, clock, outputs, run_dir, reason)
    try:
        rundir.write_summary(run_dir, summary)
    except OSError as exc:  # the end message still says what happened, from the summary in memory
        summary["message"] = message + f" (also: {rundir.SUMMARY_FILE} could not be written: {os_error_reason(exc)})"
        if summary["status"] != "failed":
            summary["status"], summary["stop_reason"] = "failed", "output_failure"
    if pending is not None:
        raise pending
    return summary

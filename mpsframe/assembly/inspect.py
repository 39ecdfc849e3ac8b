"""Text views for the command line: what ``mpsframe check`` prints about a resolved scene
(stages, phases, particle counts, lattice constants, outputs, a memory estimate), the
stage catalogue of ``mpsframe stages`` / ``info``, and the end-of-run summary table.

Plain strings only; the CLI prints them.  Lengths in m, times in s, memory in MiB.
"""
from __future__ import annotations

import inspect as _inspect
import sys
from pathlib import Path
from typing import Any, Mapping

import numba
import numpy as np
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from mpsframe.assembly import compile_ahead, rundir
from mpsframe.assembly.memory import (COMPILE_HELPER_MIB, FIRST_RUN_COMPILE_MIB, MIB, RUNTIME_BASELINE_MIB, first_run_extra_mib,
                                      helper_fits, memory_estimate, memory_for_this_run_mib, memory_warning)
from mpsframe.assembly.implied_sinks import IMPLIED_FOR, implied_sinks, output_intervals
from mpsframe.assembly.pipeline import viscous_dt_limit
from mpsframe.assembly.resolve import Resolved
from mpsframe.core.fields import FLUID
from mpsframe.geometry.lattice import (axis_aligned_faces, block_layers, face_on_lattice, layers_held, top_layer,
                                       window_sum_range)
from mpsframe.geometry.sections import SectionGeometry
from mpsframe.sinks.registry import SINKS
from mpsframe.stages.registry import REGISTRIES, STAGE_KINDS
from mpsframe.stages.solver.numba_kernels import keeps_to_one_thread


def _point(p) -> str:
    """A point or box corner (m) without the binary noise of its sum (3.7875, not 3.7874999999999996)."""
    return "[" + ", ".join(f"{c:.10g}" for c in p) + "]"


def _fmt_params(params: BaseModel) -> str:
    data = params.model_dump(mode="json", exclude_none=True)
    return ", ".join(f"{k}={v}" for k, v in data.items()) or "-"


def schedule_text(params: BaseModel, default_every_s: float) -> str:
    for key, unit in (("every_s", "s of simulated time"), ("every_steps", "steps"), ("every_wall_s", "s of wall time")):
        v = getattr(params, key, None)
        if v is not None:
            return f"every {v:g} {unit}"
    return f"every {default_every_s:g} s of simulated time (run.gauge_interval)"


def landing_lines(res: Resolved) -> list[str]:
    """A line for each output whose interval of simulated time is shorter than
    numerics.dt: the run lands on each of its times (its samples are exact), so that
    interval becomes the longest step, and the run takes that many more steps."""
    cfg = res.config
    dt, span = cfg.numerics.dt, cfg.run.end_time - cfg.run.start_time
    lines = []
    for who, every in output_intervals(cfg, res.sinks):
        if every < dt * (1.0 - 1e-9):
            lines.append(f"landing    {who} every {every:g} s is shorter than numerics.dt = {dt:g} s: the run lands "
                         f"on each of its times, so no step is longer than {every:g} s (about {span / every:.3g} "
                         f"steps where {span / dt:.3g} would do); give it an interval of at least dt, or "
                         "every_steps: 1 for a sample every step")
    return lines


# -- check ---------------------------------------------------------------------------------------------
def _window_ripple(half_width_l0: float, axes: int, what: str) -> str:
    """'' for a window of a whole number of l0; else how far off it reads ``what`` (its
    hats over ``axes`` axes), by where it stands between the lattice columns."""
    lo, hi = window_sum_range(half_width_l0)
    if hi - lo < 1e-9:
        return ""
    return (f"; not a whole number of l0, so it reads {what} between {100 * lo ** axes:.1f} and "
            f"{100 * hi ** axes:.1f} % of its value, by where it stands between lattice columns")


def fill_lines(scene, l0: float, tolerance: float = 0.005) -> list[str]:
    """How far each fluid box's volume is off because the lattice fills whole layers of l0:
    one line per box off by more than ``tolerance``, or one line saying none is."""
    out = []
    for k, block in enumerate(scene.fluid):
        layers, filled = block_layers(block.min, block.max, l0), layers_held(block, l0)
        stated = [b - a for a, b in zip(block.min, block.max)]
        held = [n * l0 for n in filled]
        dims = " x ".join(f"{v:g}" for v in stated)
        ratio = float(np.prod(held) / np.prod(stated))
        got = " x ".join(f"{v:.4g}" for v in held)
        _, part = top_layer(block.max[-1], l0)
        if filled[-1] != layers[-1]:  # fill: volume; the layer the top cuts is filled at `part` of its sites
            below = int(filled[-1])  # the whole layers under it
            out.append(f"fill       fluid[{k}] {dims} m holds {' x '.join(map(str, layers[:-1] + [below]))} layers of "
                       f"l0 and its top layer at {100 * part:.0f} % of its sites (fill: volume) = {got} m: "
                       f"{100 * (ratio - 1):+.1f} % of its volume")
        elif abs(ratio - 1.0) > tolerance:
            hint = " (fill: volume fills the top layer in part)" if part > 0 and block.fill != "volume" else ""
            out.append(f"fill       fluid[{k}] {dims} m holds {' x '.join(map(str, layers))} layers of l0 = {got} m: "
                       f"{100 * (ratio - 1):+.1f} % of its volume (each extent is rounded to whole layers){hint}")
    return out or ["fill       every fluid box is whole layers of l0"]


def snap_lines(scene, l0: float, tolerance: float = 0.1) -> list[str]:
    """Solid faces that the lattice moves: one line per axis-aligned face of the scene's
    surface that acts more than ``tolerance`` l0 from where the config puts it, or one line
    saying none does."""
    out, seen = [], set()
    for k, solid in enumerate(scene.solids):
        for path, axis, c, lo, hi in axis_aligned_faces(solid, scene.dimension, f"solids[{k}]"):
            if (axis, c) in seen:
                continue
            acts = face_on_lattice(scene, axis, c, lo, hi, l0)
            if acts is None or abs(acts - c) <= tolerance * l0:
                continue
            seen.add((axis, c))
            name = "xyz"[axis]
            out.append(f"snap       {path} face {name} = {c:g} m acts at {acts:.4g} m on the lattice "
                       f"({acts - c:+.3g} m = {(acts - c) / l0:+.2f} l0)")
    return out or [f"snap       every axis-aligned solid face acts within {tolerance:g} l0 of where the config puts it"]


def gate_lines(scene, gate_of_particle) -> list[str]:
    """One line per gate: its particles and its lift (none when the scene has no gate)."""
    out = []
    for k, gate in enumerate(scene.gates):
        count = int((gate_of_particle == k + 1).sum()) if gate_of_particle is not None else 0
        rise = gate.rise_at(float("inf"))
        opened = gate.start + rise / gate.lift_speed
        out.append(f"gate       gates[{k}] {gate.min} .. {gate.max} m, {count} wall particles: rises {rise:g} m "
                   f"at {gate.lift_speed:g} m/s from t = {gate.start:g} s (open at t = {opened:.4g} s)")
    return out


def inflow_lines(scene, buffers, t0: float, t1: float, fluid_x: np.ndarray | None = None) -> list[str]:
    """One line per inflow: its face, its buffer, its rate and what enters by ``t1`` (s);
    for a critical entry, the rows the water standing at the face at ``t0`` opens
    (``fluid_x``, the fluid's positions, m), where it is deeper than h_c."""
    out = []
    d = scene.dimension
    unit, vol = ("m^2/s", "m^2") if d == 2 else ("m^3/s", "m^3")
    for f, b in zip(scene.inflows, buffers):
        area = b.area
        peak = _peak_discharge(f)
        if f.velocity is not None:
            rate = f"{f.velocity:g} m/s = {f.rate_at(0.0, area):.4g} {unit}"
        elif isinstance(f.discharge, list):
            rate = f"hydrograph of {len(f.discharge)} points, peak {peak:.4g} {unit} ({_peak_speed(f, b):.3g} m/s)"
        else:
            rate = f"{peak:g} {unit} ({_peak_speed(f, b):.3g} m/s)"
        if b.critical:
            rate += (f", entering at its critical depth: up to {b.entry_rows(peak)} of the face's {b.row_count} rows, "
                     "more where the water downstream stands deeper")
            standing = b.standing_rows(fluid_x) if fluid_x is not None else 0
            if standing > b.entry_rows(f.rate_at(t0, area)):
                rate += f" (at the start {standing}: the water standing at the face)"
        entered = f.volume_by(t1, area) - f.volume_by(t0, area)
        per = b.l0 ** d
        out.append(f"inflow     {f.name}: {'xyz'[f.axis]} = {f.at:g} m along {f.direction}, {b.per_layer} particles a "
                   f"layer (lattice area {area:.4g} {'m' if d == 2 else 'm^2'}), buffer {b.layers} layers; {rate}; "
                   f"{entered:.4g} {vol} by t = {t1:g} s, about {entered / per:,.0f} particles")
    return out


def _peak_discharge(f) -> float:
    """An inflow's largest discharge (m^2/s in 2D, m^3/s in 3D); None for one given by velocity."""
    return max(q for _, q in f.discharge) if isinstance(f.discharge, list) else f.discharge


def _peak_speed(f, b) -> float:
    """The fastest the water of inflow ``f`` (buffer ``b``) enters, m/s."""
    return b.entry_speed(f.rate_at(0.0, b.area) if f.velocity is not None else _peak_discharge(f))


def inflow_step_lines(cfg, buffers) -> list[str]:
    """A line for each inflow whose entry speed at its peak makes the Courant limit cut the
    step below numerics.dt: a discharge in the wrong unit shows here as steps of 1e-13 s."""
    n = cfg.numerics
    out = []
    for f, b in zip(cfg.scene.inflows, buffers):
        speed = _peak_speed(f, b)
        if n.courant is not None and speed > 0 and n.courant * n.l0 / speed < n.dt:
            out.append(f"           inflow {f.name} enters at up to {speed:.3g} m/s, at which the Courant limit cuts "
                       f"every step to {n.courant * n.l0 / speed:.3g} s (courant l0 / speed)")
    return out


def threads_line(res: Resolved, ppe_nnz: int) -> str:
    """How many threads numba's loops get, and whether the PPE solve keeps to one
    (a numba solver's ``parallel_nonzeros``; stages/solver/numba_kernels.py)."""
    threads = numba.get_num_threads()
    text = f"threads    {threads} numba thread{'s' if threads != 1 else ''} (NUMBA_NUM_THREADS)"
    limit = getattr(res.stages["solver"].params, "parallel_nonzeros", None)
    if limit is not None and threads > 1:
        where = ("one thread, below" if keeps_to_one_thread(ppe_nnz, limit, threads)
                 else f"all {threads} threads, at or above")
        text += (f"; the PPE, about {ppe_nnz:,} non-zeros at the start, is solved on {where} the solver's "
                 f"parallel_nonzeros = {limit:,}")
    return text


def compile_line(res: Resolved, particles: int, fits: bool = True) -> str:
    """Whether a run that finds numba's cache short of kernels compiles them in two
    processes (assembly/compile_ahead.py), and at which l0 the helper builds the scene;
    ``fits``: whether the helper fits in memory beside the run (memory.helper_fits)."""
    start, why_not = compile_ahead.wanted(res.config.run.compile_ahead, fits)
    if not start:
        return f"compiling  kernels missing from numba's cache are compiled by the run alone ({why_not})"
    num = res.config.numerics
    helper_l0 = compile_ahead.helper_l0(num.l0, res.config.scene.dimension, particles)
    at = f"the scene at l0 = {helper_l0:.3g} m" if helper_l0 != num.l0 else "the same scene"
    return ("compiling  kernels missing from numba's cache (a first run) are compiled by the run and a helper "
            f"process beside it, the later phases' on {at} (run.compile_ahead)")


def check_report(res: Resolved, sim, source: Path | None = None) -> str:
    """The text of ``mpsframe check``: the resolved pipeline of ``res`` built as ``sim``."""
    cfg = res.config
    num, ctx, sc = cfg.numerics, sim.ctx, cfg.scene
    l0 = num.l0
    counts = sim.particles.counts()
    lines = [f"config {source or '(in memory)'} is valid.", ""]
    lines.append(f"scene      {sc.name}: {sc.dimension}D, domain {_point(sc.domain.min)} .. {_point(sc.domain.max)} m")
    buffer = f", inflow buffer {counts['inflow_buffer']}" if "inflow_buffer" in counts else ""
    lines.append(f"particles  fluid {counts['fluid']}, wall {counts['wall']}, dummy {counts['dummy']}{buffer}"
                 f" (total {sim.state.n}) on the lattice of l0 = {l0:g} m")
    courant = f", courant {num.courant:g} (dt = min(dt, courant l0 / max|v|))" if num.courant else ", fixed"
    lines.append(f"time       dt = {num.dt:g} s{courant}; t = {cfg.run.start_time:g} .. {cfg.run.end_time:g} s"
                 + (f", at most {cfg.run.max_steps} steps" if cfg.run.max_steps else ""))
    viscous = viscous_dt_limit(l0, ctx.nu)
    if viscous < num.dt:  # a viscosity given in the wrong unit makes a run of millions of steps
        steps = (cfg.run.end_time - cfg.run.start_time) / viscous
        lines.append(f"           the viscous limit 0.2 l0^2 / nu = {viscous:.3g} s (physics.nu = {ctx.nu:g} m^2/s) "
                     f"cuts every step below dt: at least {steps:.3g} steps")
    lines.append(f"radii      re_number_density = {num.re_number_density:g} l0 = {ctx.re_n:.4g} m; "
                 f"re_gradient = {num.re_gradient:g} l0 = {ctx.re_grad:.4g} m; "
                 f"re_laplacian = {num.re_laplacian:g} l0 = {ctx.re_lap:.4g} m")
    lines.append(f"lattice    n0 = {ctx.n0:.6g} (at re_number_density), n0_grad = {ctx.n0_grad:.6g}, "
                 f"n0_lap = {ctx.n0_lap:.6g}, lambda = {ctx.lam:.6g} m^2")
    lines.append(f"layers     wall {num.wall_layers}, dummy {num.dummy_layers}")
    lines += gate_lines(sc, sim.particles.gate)
    lines += inflow_lines(sc, sim.particles.inflows, cfg.run.start_time, cfg.run.end_time,
                          sim.state["x"][sim.state["type"] == FLUID])
    lines += inflow_step_lines(cfg, sim.particles.inflows)
    lines += fill_lines(sc, l0)
    lines += snap_lines(sc, l0)
    lines += landing_lines(res)
    lines.append("")
    lines.append("stages")
    for kind in STAGE_KINDS:
        st = res.stages[kind]
        origin = REGISTRIES[kind].origin_of(st.name)
        lines.append(f"  {kind:<13}{st.name:<22}{_fmt_params(st.params)}   [{origin}]")
    lines.append("")
    lines.append("phases     " + " -> ".join(sim.phase_names()))
    mem, have = memory_estimate(sim), memory_for_this_run_mib()
    fits = helper_fits(sim, have, mem)
    lines.append(threads_line(res, mem["ppe_nnz"]))
    lines.append(compile_line(res, sim.state.n, fits))
    lines.append("")
    if sc.gauges:
        lines.append(f"gauges     window half-width {sc.gauge_window:g} l0 = {sc.gauge_window * l0:.4g} m, "
                     f"sampled every {cfg.run.gauge_interval:g} s{_window_ripple(sc.gauge_window, sc.dimension - 1, 'a resting layer')}")
        for g in sc.gauges:
            ref = f", reference {g.reference}" if g.reference else ""
            lines.append(f"  {g.name:<12} at {_point(g.position)} m{ref}")
    else:
        lines.append("gauges     none")
    if sc.sections:
        lines.append(f"sections   window half-width {sc.section_window:g} l0 = {sc.section_window * l0:.4g} m; "
                     f"discharge in {'m^2/s per unit width' if sc.dimension == 2 else 'm^3/s'}"
                     f"{_window_ripple(sc.section_window, 1, 'a uniform flow')}")
        normals = SectionGeometry(sc).normal
        for s, n in zip(sc.sections, normals):
            lines.append(f"  {s.name:<12} " + (f"x = {s.position[0]:g} m, positive along +x" if sc.dimension == 2
                                                 else f"from {_point(s.start)} to {_point(s.end)} m, positive along "
                                                 f"{_point(np.round(n, 3) + 0.0)}"))
    if sc.probes:
        lines.append(f"probes     radius {sc.probe_radius:g} l0 = {sc.probe_radius * l0:.4g} m; the fluid's pressure carried "
                     "hydrostatically to the point, Pa")
        for p in sc.probes:
            ref = f", reference {p.reference}" if p.reference else ""
            lines.append(f"  {p.name:<12} at {_point(p.position)} m{ref}")
    lines.append("outputs")
    gi = cfg.run.gauge_interval
    for implied in implied_sinks(cfg, res.sinks):
        lines.append(f"  {implied.name} (added because the scene has {IMPLIED_FOR[implied.name]})  every {gi:g} s of "
                     "simulated time")
    for s in res.sinks:
        lines.append(f"  {s.name:<14} {schedule_text(s.params, gi)}; {_fmt_params(s.params)}   [{SINKS.origin_of(s.name)}]")
    if not res.sinks and not sc.gauges and not sc.sections and not sc.inflows:
        lines.append("  none (only config.resolved.yaml, final_state.npz and summary.json are written)")
    every = res.config.run.checkpoint_every_wall_s
    state_mib = sum(sim.state[k].nbytes for k in rundir.STATE_KEYS if k in sim.state) / MIB
    lines.append(f"state      {rundir.FINAL_STATE_FILE} (about {state_mib:.3g} MiB) when the run ends"
                 + (f" and every {every:g} s of wall time, for 'mpsframe resume' after a kill "
                    "(run.checkpoint_every_wall_s)" if every is not None else " (run.checkpoint_every_wall_s: null)"))
    lines.append("")
    lines.append(f"memory     about {mem['total'] / MIB:.1f} MiB, plus about {RUNTIME_BASELINE_MIB} MiB for Python and "
                 f"numba: particle arrays {mem['particle_arrays'] / MIB:.2f} MiB, "
                 f"neighbour list {mem['neighbour_list'] / MIB:.2f} MiB ({mem['neighbours_per_particle']} candidates "
                 f"per particle, skin {mem['skin_m']:.3g} m), PPE matrix {mem['ppe_matrix'] / MIB:.2f} MiB "
                 f"(nnz about {mem['ppe_nnz']}), solver {mem['solver_workspace'] / MIB:.2f} MiB "
                 f"({res.stages['solver'].name}: vectors and preconditioner)"
                 + (f", sink frames {mem['sink_frames'] / MIB:.2f} MiB (two copies of the fields the outputs take; "
                    f"up to {mem['sink_frames_worst'] / MIB:.1f} MiB while a sink falls behind)"
                    if mem["sink_frame"] else ""))
    helper = compile_ahead.wanted(res.config.run.compile_ahead, fits)[0]
    lines.append(f"first run  where numba's cache lacks the scene's kernels, compiling them holds up to about "
                 f"{FIRST_RUN_COMPILE_MIB} MiB more until the first step has ended"
                 + (f", and the helper process up to about {COMPILE_HELPER_MIB} MiB beside it" if helper else ""))
    warning = memory_warning(sim, have, mem, first_run_extra_mib(helper))
    if warning:
        lines.append(f"warning    {warning}")
    return "\n".join(lines)


# -- stage catalogue -------------------------------------------------------------------------------------
def _type_name(annotation) -> str:
    if annotation is None:
        return "None"
    if isinstance(annotation, type):
        return annotation.__name__
    return str(annotation).replace("typing.", "")


def param_rows(params_model: type[BaseModel]) -> list[tuple[str, str, str, str]]:
    """(name, type, default, description) per field of a Params model."""
    rows = []
    for name, f in params_model.model_fields.items():
        if f.default is PydanticUndefined and f.default_factory is None:
            default = "(required)"
        elif f.default_factory is not None:
            default = repr(f.default_factory())
        else:
            default = repr(f.default)
        rows.append((name, _type_name(f.annotation), default, f.description or ""))
    return rows


def _registries(kind: str | None):
    kinds = list(STAGE_KINDS) + ["sink"]
    if kind is not None:
        if kind not in kinds:
            from mpsframe.registry import RegistryError

            raise RegistryError(f"unknown stage kind '{kind}'; valid: {', '.join(kinds)}")
        kinds = [kind]
    return [(k, SINKS if k == "sink" else REGISTRIES[k]) for k in kinds]


def _one_line(impl) -> str:
    """First line of the class's own docstring, else of its module's."""
    doc = impl.__dict__.get("__doc__") or getattr(sys.modules.get(impl.__module__), "__doc__", None) or ""
    return _inspect.cleandoc(doc).split("\n")[0] if doc.strip() else ""


def stages_report(kind: str | None = None) -> str:
    """Every registered implementation per kind, with origin and parameters."""
    lines = []
    for k, reg in _registries(kind):
        lines.append(f"{k}:")
        for e in reg.entries():
            summary = _one_line(e.impl)
            lines.append(f"  {e.name}  [{e.origin}]" + (f"  {summary}" if summary else ""))
            for name, typ, default, desc in param_rows(e.impl.Params):
                lines.append(f"      {name}: {typ} = {default}" + (f"  -- {desc}" if desc else ""))
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def info_report(spec: str) -> str:
    """``KIND.NAME``: module + class docstring and the parameter schema of one stage."""
    import json

    from mpsframe.registry import RegistryError

    if "." not in spec:
        raise RegistryError(f"'{spec}' must be KIND.NAME, e.g. kernel.singularity_free or sink.vtk")
    kind, name = spec.split(".", 1)
    (_, reg), = _registries(kind)
    impl = reg.get(name)
    module = sys.modules.get(impl.__module__)
    parts = [f"{kind}.{name}  [{reg.origin_of(name)}]", ""]
    mdoc = _inspect.getdoc(module) if module else None
    cdoc = impl.__dict__.get("__doc__")
    for doc in (mdoc, _inspect.cleandoc(cdoc) if cdoc else None):
        if doc:
            parts += [doc, ""]
    parts.append("parameters:")
    rows = param_rows(impl.Params)
    parts += [f"  {n}: {t} = {d}" + (f"  -- {desc}" if desc else "") for n, t, d, desc in rows] or ["  (none)"]
    parts += ["", "JSON schema of the parameters:", json.dumps(impl.Params.model_json_schema(), indent=2)]
    return "\n".join(parts) + "\n"


# -- run summary ------------------------------------------------------------------------------------------
def _s(v: Any, fmt: str = ".3g") -> str:
    return "?" if v is None else format(v, fmt)


def _phase_lines(summary: dict[str, Any]) -> list[str]:
    """The time per phase, with the first step of each segment apart where the summary
    records it: that step compiles the numba kernels (or loads their cache), which on a
    first run can outweigh all the steps after it."""
    phases = dict(summary.get("phase_time_s") or {})
    if not phases:
        return []
    loop = summary.get("loop_wall_s") or 0.0
    rows = list(phases.items()) + [("(outputs, solver side)", summary.get("output_prepare_s", 0.0))]
    first = summary.get("first_step_phase_s")
    if first is None:  # a summary written before the first step was kept apart
        return ["  phases        seconds   % of the stepping wall time"] + [
            f"    {name:<24}{sec:9.3f}  {100.0 * sec / loop if loop > 0 else 0.0:5.1f}%" for name, sec in rows]
    first_walls = [sg.get("first_step_s") for sg in summary.get("segments") or []]
    warm_loop = loop - sum(w for w in first_walls if w is not None)
    lines = ["  phases        seconds   % of the stepping wall time, after the first step"
             " + the first step (s; numba compile or cache load)"]
    for name, sec in rows:
        once = float(first.get(name, 0.0))
        warm = sec - once
        pct = 100.0 * warm / warm_loop if warm_loop > 0 else 0.0
        lines.append(f"    {name:<24}{warm:9.3f}  {pct:5.1f}%  + {once:.3f}")
    return lines


def summary_table(summary: Mapping[str, Any]) -> str:
    """The end-of-run table printed by ``mpsframe run``."""
    p = summary.get("particles", {})
    lines = [f"run {summary['status']}: {summary.get('message', '')}"]
    built = sum(p.get(k, 0) for k in ("fluid", "wall", "dummy", "inflow_buffer"))
    now = summary.get("particles_total", 0)
    entered = summary.get("injected_particles") or 0
    removed = summary.get("removed_particles")
    removed = max(built + entered - now, 0) if removed is None else removed  # a summary older than the key
    changes = ([f"{entered} fluid entered through the inflows"] if entered else []) + \
        ([f"{removed} fluid left through the open outlet"] if removed else [])
    left = f"; {', '.join(changes)}, {now} remain" if changes else ""
    buffer = f", inflow buffer {p['inflow_buffer']}" if "inflow_buffer" in p else ""
    lines.append(f"  particles     fluid {p.get('fluid', 0)}, wall {p.get('wall', 0)}, dummy {p.get('dummy', 0)}{buffer}"
                 f" (total {built} at the start{left})")
    per_inflow = summary.get("inflow_particles") or {}
    if len(per_inflow) > 1 and entered:
        lines.append("  inflows       entered through " + ", ".join(f"'{k}' {v}" for k, v in per_inflow.items()))
    for name, (fewest, most) in (summary.get("inflow_entry_rows") or {}).items():
        lines.append(f"  inflows       '{name}' entered through its lowest {fewest} to {most} rows" if fewest < most else
                     f"  inflows       '{name}' entered through its lowest {most} rows")
    for name, count in (summary.get("inflow_backflow") or {}).items():
        if count:
            lines.append(f"  inflows       up to {count} fluid particles stood more than l0 behind the face of inflow "
                         f"'{name}': the water downstream rose above the face and ran back over it (raise its max, "
                         "or lower its rate)")
    dt = summary.get("dt_s") or {}
    dt_range = f"; dt {dt['min']:.3g} to {dt['max']:.3g} s" if dt.get("min") is not None else ""
    lines.append(f"  steps         {summary['steps']}, t = {summary['t_reached']:.6g} s of end_time "
                 f"{summary['end_time']:g} s{dt_range}")
    lines.append(f"  wall time     {_s(summary['wall_time_s'])} s; before the first step {_s(summary['startup_s'])} s "
                 f"(from {summary.get('startup_from', '?')}); build {_s(summary['compile_time_s'])} s; "
                 f"first step {_s(summary['first_step_s'])} s (numba compile or cache load)")
    helper = ((summary.get("segments") or [{}])[-1]).get("compile_ahead") or {}
    if helper.get("started"):
        lines.append(f"  compiling     a helper process compiled the later phases' kernels beside the run for "
                     f"{helper['ran_s']:.1f} s (run.compile_ahead; numba's cache was missing kernels)"
                     + (f", peak {helper['peak_memory_mib']:.0f} MiB resident" if helper.get("peak_memory_mib") else ""))
    lines.append(f"  speed         {_s(summary.get('steps_per_s'), '.4g')} steps/s, "
                 f"{_s(summary.get('particle_steps_per_s'), '.4g')} particle-steps/s (after the first step)")
    if summary.get("peak_memory_mib") is not None:
        lines.append(f"  memory        peak {summary['peak_memory_mib']:.0f} MiB resident (the process, Python and "
                     "numba included; `mpsframe check` estimates it before a run)")
    lines.extend(_phase_lines(summary))
    sol = summary.get("solver") or {}
    if sol.get("solves"):
        alone = sol.get("one_thread_solves") or 0
        on_one = f" ({alone} on one numba thread)" if alone else ""
        lines.append(f"  solver        {sol['solves']} solves{on_one}, iterations mean {sol['iterations_mean']:.1f}, "
                     f"max {sol['iterations_max']}, max relative residual {sol['relative_residual_max']:.2g}")
    sinks = summary.get("sinks") or {}
    if sinks:
        lines.append("  outputs")
        width = max(16, max(len(label) + 2 for label in sinks))
        for label, st in sinks.items():
            where = ", ".join(st.get("outputs") or []) or "-"
            lines.append(f"    {label:<{width}}{st['written']} written, {st['dropped']} dropped, "
                         f"{st['write_time_s']:.3g} s writing -> {where}")
            lines.extend(f"    {'':<{width}}{note}" for note in st.get("notes") or [])
    lines.append(f"  files         {summary['run_dir']}")
    return "\n".join(lines)

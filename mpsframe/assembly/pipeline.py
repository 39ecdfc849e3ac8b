"""Bind a resolved scene into one runnable time step, compiled once per scene.

The step is a short named list of phases, written out once in the order of the
paper's algorithm (SPEC §1, eqs. 8-12).  A phase is assembled only when the scene
needs it — no viscosity phase for nu = 0, no start-of-step number density unless a
stage reads it, no collision phase for ``collision: none`` — and only the fields the
assembled phases touch are allocated (DESIGN §4).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp

from mpsframe.assembly.context import scene_context
from mpsframe.assembly.inflows import InflowFailure, inflow_phase, inflow_speeds
from mpsframe.assembly.resolve import Resolved
from mpsframe.config.models import downward_g
from mpsframe.core.boundary import enforce_wall_clearance, wall_patch_radius
from mpsframe.core.integrate import add_gravity, correct, count_outside, predict, pressure_velocity_change
from mpsframe.core.neighbours import build_skinned_rows, pairs_within
from mpsframe.core.operators import compute_laplacian_vector, compute_number_density, max_speed
from mpsframe.core.skin import count_outrun, local_skins
from mpsframe.core.ppe import assemble_ppe, assemble_ppe_corrected, gather_pressure, number_unknowns, scatter_pressure
from mpsframe.core.state import NeighbourList, ParticleState
from mpsframe.geometry.inflow import travelled_by
from mpsframe.geometry.lattice import ParticleSet, build_particles
from mpsframe.stages.base import BuildContext


# pairs_at_r_star: the skin is dropped where the list holds about this many times the pairs
# of its radius, ((r + skin) / r)^D; dropping costs 1.3 passes over the list and the phases
# after it make about 9 (bend90 at l0 = 0.04 m).  PAIR_MARGIN keeps pairs that round-off puts
# exactly at a radius (the stages test their own radii again).
PAIR_RATIO_WORTH_DROPPING = 1.2
PAIR_MARGIN = 1.0 + 1e-9
# neighbours: each particle's skin is this many times the step of the fastest fluid within
# reach of it (core/skin.py); None gives every particle the common skin, half of
# 2 dt (max|v| + g dt).  Twice left no particle outrunning its skin in bend90, building3d
# and cadam2d states with the water at speed (docs/performance.md).
LOCAL_SKIN_FACTOR: float | None = 2.0


class StepFailure(RuntimeError):
    """A guard stopped the run; ``phase`` names the stage that failed."""

    def __init__(self, phase: str, message: str):
        super().__init__(message)
        self.phase = phase


def viscous_dt_limit(l0: float, nu: float) -> float:
    """The longest step (s) the explicit viscous term takes stably, 0.2 l0^2 / nu
    (l0 in m, nu in m^2/s); no limit without viscosity."""
    return 0.2 * l0**2 / nu if nu > 0 else math.inf


@dataclass
class Phase:
    name: str
    run: Callable[[float], None]
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()


@dataclass
class SolverStats:
    solves: int = 0
    iterations_total: int = 0
    iterations_max: int = 0
    residual_max: float = 0.0
    unknowns_last: int = 0
    nonzeros_last: int = 0
    # solves a numba solver ran on one thread: below its parallel_nonzeros, or numba has one
    one_thread_solves: int = 0

    def add(self, iterations: int, residual: float, unknowns: int, nonzeros: int = 0,
            threads: int | None = None) -> None:
        self.solves += 1
        self.one_thread_solves += int(threads == 1)
        self.iterations_total += iterations
        self.iterations_max = max(self.iterations_max, iterations)
        self.residual_max = max(self.residual_max, residual)
        self.unknowns_last = unknowns
        self.nonzeros_last = nonzeros

    @classmethod
    def from_dict(cls, d: dict) -> "SolverStats":
        """The inverse of :meth:`as_dict` (a resumed run continues the counts)."""
        return cls(int(d.get("solves", 0)), int(d.get("iterations_total", 0)), int(d.get("iterations_max", 0)),
                   float(d.get("relative_residual_max") or 0.0), int(d.get("unknowns_last", 0)),
                   int(d.get("nonzeros_last", 0)), int(d.get("one_thread_solves", 0)))

    def as_dict(self) -> dict:
        return {
            "solves": self.solves,
            "iterations_total": self.iterations_total,
            "iterations_mean": self.iterations_total / self.solves if self.solves else 0.0,
            "iterations_max": self.iterations_max,
            "relative_residual_max": self.residual_max,
            "unknowns_last": self.unknowns_last,
            "nonzeros_last": self.nonzeros_last,
            "one_thread_solves": self.one_thread_solves,
        }


#: the phases that measure n and the free surface where the particles stand (Simulation.measure_start)
START_MEASURES = ("neighbours", "pairs_at_r_star", "number_density", "free_surface")


@dataclass
class Simulation:
    """The assembled solver of one scene: particle state, phases, and their timers."""

    res: Resolved
    ctx: BuildContext
    particles: ParticleSet
    state: ParticleState
    phases: list[Phase]
    t: float = 0.0
    step_index: int = 0
    dt: float = 0.0
    timers: dict[str, float] = field(default_factory=dict)
    solver_stats: SolverStats = field(default_factory=SolverStats)
    nbrs: NeighbourList | None = None
    near: NeighbourList | None = None  # the pairs within the stages' radii (see _assemble_phases)
    # the same two lists without their skin, at the predicted positions r* (collision to correction)
    nbrs_at_r_star: NeighbourList | None = None
    near_at_r_star: NeighbourList | None = None
    compile_time_s: float = 0.0
    removed: int = 0  # fluid particles removed through an open domain boundary
    injected: int = 0  # fluid particles that entered through the inflows
    entered: dict[str, int] = field(default_factory=dict)  # the same, per inflow
    # per inflow, the distance (m) its buffer has travelled, which fixes where it stands
    # (geometry/inflow.py); it grows each step (assembly/inflows.py)
    travel: dict[str, float] = field(default_factory=dict)
    # per critical inflow, the fewest and most rows its layers entered through
    entry_rows: dict[str, tuple[int, int]] = field(default_factory=dict)
    # per inflow, the most fluid particles seen more than l0 behind its face (water that rose
    # above the face and ran back over the buffer; assembly/inflows.py)
    backflow: dict[str, int] = field(default_factory=dict)
    # steps whose list was rebuilt with the common skin: a particle outran its own skin
    skin_rebuilds: int = 0
    dt_min: float = math.inf  # s, the shortest and longest steps taken (summary.json)
    dt_max: float = 0.0
    # offers the list measure_start built to the first step (set by _assemble_phases)
    keep_start_lists: Callable[[float], None] | None = None

    # -- stepping -----------------------------------------------------------------------
    def choose_dt(self, limit: float = math.inf, then: float = math.inf) -> float:
        """dt = min(numerics.dt, courant * l0 / max|v|), shortened to land on ``limit`` (s).

        The last stretch before ``limit`` is split into two equal steps rather than a full
        step and a remainder: no step is shorter than half the chosen dt.  A remainder of
        a microsecond is what the mixed source (eq. 13) cannot take: its density term's
        velocity correction scales as 1/dt, and one such step threw water 1 m above the
        surface in Case A.  ``then`` is the landing after ``limit`` (the end time): when
        it is less than half a step beyond ``limit``, the step lands on ``then`` instead,
        since landing on both would leave a sliver between them.
        """
        n = self.res.config.numerics
        dt = n.dt
        if n.courant is not None:
            vmax = max_speed(self.state["v"], self.state["type"])
            if self.particles.inflows:  # the water leaves an inflow's face at its speed
                vmax = max(vmax, inflow_speeds(self, self.t), inflow_speeds(self, min(limit, self.t + dt)))
            if vmax > 0:
                dt = min(dt, n.courant * n.l0 / vmax)
        dt = min(dt, viscous_dt_limit(n.l0, self.ctx.nu))
        if then - limit < 0.5 * (1.0 - 1e-6) * dt:  # exactly half a step away is landed on, as in Outputs.emit
            limit = then
        remaining = limit - self.t
        if remaining < dt * (1 + 1e-9):
            dt = max(remaining, 1e-12)
        elif remaining < 2.0 * dt:
            dt = 0.5 * remaining
        return dt

    def step(self, dt: float) -> None:
        self.dt = dt
        self.dt_min = min(self.dt_min, dt)
        self.dt_max = max(self.dt_max, dt)
        for phase in self.phases:
            t0 = time.perf_counter()
            phase.run(dt)
            self.timers[phase.name] = self.timers.get(phase.name, 0.0) + time.perf_counter() - t0
        self.t += dt
        self.step_index += 1

    def phase_names(self) -> list[str]:
        return [p.name for p in self.phases]

    def measure_start(self) -> None:
        """Number density n (eq. 5) and the free-surface flags (eqs. 14-16) of the state as
        it stands, before any step: the first frame shows them instead of zeros.  Nothing
        else changes; every step computes both again at its predicted positions."""
        dt = self.res.config.numerics.dt
        for phase in self.phases:
            if phase.name in START_MEASURES:
                phase.run(dt)
                if phase.name == "neighbours" and self.keep_start_lists is not None:
                    self.keep_start_lists(dt)


def build_simulation(res: Resolved) -> Simulation:
    """Generate particles, build every chosen stage and assemble the phase list."""
    cfg = res.config
    n = cfg.numerics
    t_compile = time.perf_counter()
    kernel = res.stages["kernel"].build(scene_context(cfg))
    ctx = scene_context(cfg, kernel)
    particles = build_particles(cfg.scene, n.l0, n.wall_layers, n.dummy_layers, n.wall_clearance * n.l0,
                                start_time=cfg.run.start_time, gravity=downward_g(cfg.physics.gravity))
    state = ParticleState.from_arrays(particles.x, particles.type, particles.v, particles.normal, particles.depth)
    if particles.gate is not None:
        state.arrays["gate"] = particles.gate
        state.arrays["x_built"] = particles.x.copy()
    if particles.inflow is not None:
        state.arrays["inflow"] = particles.inflow
    sim = Simulation(res, ctx, particles, state, [], t=cfg.run.start_time)
    sim.entered = {f.name: 0 for f in cfg.scene.inflows}
    sim.travel = {b.name: travelled_by(f, b, cfg.run.start_time) for f, b in zip(cfg.scene.inflows, particles.inflows)}
    sim.phases = _assemble_phases(sim)
    for ph in sim.phases:
        state.ensure(f for f in ph.reads + ph.writes if f not in state)
    state.ensure(["n", "surface"])
    sim.compile_time_s = time.perf_counter() - t_compile
    return sim


def list_radii(ctx: BuildContext) -> tuple[float, float, bool]:
    """The neighbour lists' radii (m) and whether there are two lists: every stage's
    pairs lie within the first; number density, free surface, source, gradient,
    collision, shifting, friction and wall clearance reach no farther than the second,
    which is kept as a list of its own where it is much shorter (in 3D the Laplacian's
    radius holds 3x the pairs)."""
    r_max = max(ctx.re_n, ctx.re_grad, ctx.re_lap)
    r_near = max(ctx.re_n, ctx.re_grad, 2.0 * ctx.l0)
    return r_max, r_near, r_near < 0.9 * r_max


def _assemble_phases(sim: Simulation) -> list[Phase]:
    res, ctx, st = sim.res, sim.ctx, sim.state
    cfg = res.config
    num = cfg.numerics
    stages = res.stages
    weight = ctx.kernel
    dim = ctx.dim
    r_max, r_near, two = list_radii(ctx)
    lo = np.asarray(cfg.scene.domain.min, float)
    hi = np.asarray(cfg.scene.domain.max, float)
    gravity = ctx.gravity
    lap_coef = 2 * dim / (ctx.n0_lap * ctx.lam)  # eq. (6)
    qc = cfg.physics.rho * num.compressibility  # divided by dt^2 per step
    detect = stages["free_surface"].build(ctx)
    fill_source = stages["ppe_source"].build(ctx)
    gradient = stages["gradient"].build(ctx)
    solve = stages["solver"].build(ctx)
    collide = stages["collision"].build(ctx)
    shift = stages["shifting"].build(ctx)
    rub = stages["friction"].build(ctx)
    reads_all = set()
    for kind in ("free_surface", "ppe_source", "gradient", "collision", "shifting"):
        reads_all |= set(stages[kind].fields_read())
    phases: list[Phase] = []
    if cfg.scene.gates:
        phases.append(Phase("gates", _gate_motion(sim), ("gate", "x_built"), ("x", "v")))
    if sim.particles.inflows:
        feed = inflow_phase(sim)

        def inflows(dt):
            try:
                feed(dt)
            except InflowFailure as exc:
                raise StepFailure("inflows", str(exc)) from None

        phases.append(Phase("inflows", inflows, ("inflow",), ("x", "v", "type", "normal", "depth")))

    lists = {}  # where and with which skins the step's list was built (the checks below)
    g_abs = float(np.linalg.norm(gravity))  # m/s^2

    def build_lists(x, skin, reach):
        start, index, near_start, near_index = build_skinned_rows(
            x, r_max, r_near if two else 0.0, st["type"] == 0, skin, reach)
        sim.nbrs = NeighbourList(start, index, reach)
        sim.near = NeighbourList(near_start, near_index, r_near + reach - r_max) if two else sim.nbrs

    def neighbours(dt):
        # the skins keep the list valid for the rest of this step's motion
        if _start_lists_still_fit(dt):
            return
        vmax = max_speed(st["v"], st["type"])
        if not math.isfinite(vmax):
            raise StepFailure("neighbours", "a fluid velocity is NaN or infinite")
        common = 2.0 * dt * (vmax + g_abs * dt) + 1e-6 * num.l0  # of a pair
        # rows for fluid particles only: no stage reads a wall particle's neighbours
        # (walls are not PPE unknowns), and walls are most of a 3D scene's particles
        # the last step's lists go before the new ones are built (peak memory)
        sim.nbrs = sim.near = sim.nbrs_at_r_star = sim.near_at_r_star = None
        x = st["x"]
        if lists.get("n") != st.n:
            lists.update(n=st.n, x_built=np.empty_like(x), skin=np.empty(st.n))
        lists["common"] = common
        if LOCAL_SKIN_FACTOR is None:
            give_every_particle_the_common_skin()
        else:
            # at most the common skin of a pair: a particle moving faster than its gravity step
            # allows (a corner of a collapsing column) stays covered against a still neighbour
            lists["mean_skin"] = local_skins(x, st["v"], st["type"], r_max + common, dt, g_abs, LOCAL_SKIN_FACTOR,
                                             common, lists["skin"])
            lists["local"] = True
        np.copyto(lists["x_built"], x)
        build_lists(x, lists["skin"], r_max + common)

    def _start_lists_still_fit(dt):
        """True once, in the first step, when the lists measure_start built are those this
        step would build: the same particles at the same positions and velocities, the
        same dt (a bend90 start at l0 = 0.02 m spends about 0.5 s on the search)."""
        start = lists.pop("start", None)
        if start is None or sim.nbrs is None:
            return False
        # the generation changes with every particle removed or added (ParticleState.keep/append)
        fits = (start["dt"] == dt and start["generation"] == st.generation
                and np.array_equal(start["v"], st["v"]) and np.array_equal(lists["x_built"], st["x"]))
        if fits:  # the step's own phases at r* rebuild these from the step's lists
            sim.nbrs_at_r_star = sim.near_at_r_star = None
        return fits

    def keep_start_lists(dt):
        """measure_start's list, offered to the first step (_start_lists_still_fit)."""
        lists["start"] = {"dt": dt, "generation": st.generation, "v": st["v"].copy()}

    sim.keep_start_lists = keep_start_lists

    def give_every_particle_the_common_skin():
        lists["skin"].fill(0.5 * lists["common"])
        lists.update(local=False, mean_skin=0.5 * lists["common"])

    def list_valid_here():
        """Rebuild the step's list with the common skin if a particle has outrun its own
        since the list was built; the same list then as with LOCAL_SKIN_FACTOR = None."""
        # no list of the neighbours phase (compile_ahead's lists): nothing to check
        if not lists.get("local") or count_outrun(st["x"], lists["x_built"], lists["skin"]) == 0:
            return
        give_every_particle_the_common_skin()
        sim.nbrs = sim.near = None
        build_lists(lists["x_built"], lists["skin"], r_max + lists["common"])
        sim.skin_rebuilds += 1

    def near_list_here():
        list_valid_here()
        return sim.near

    phases.append(Phase("neighbours", neighbours, ("x",)))

    if "n_k" in reads_all:
        phases.append(Phase(
            "number_density_k",
            lambda dt: compute_number_density(st["x"], sim.near.start, sim.near.index, ctx.kernel_id, weight, ctx.re_n, st["n_k"]),
            ("x",), ("n_k",),
        ))

    if ctx.nu > 0:
        phases.append(Phase(
            "viscosity",  # nu lap(V), eq. (6) applied to V for eq. (8)
            lambda dt: compute_laplacian_vector(st["x"], st["v"], st["type"], sim.nbrs.start, sim.nbrs.index, ctx.kernel_id, weight, ctx.re_lap, lap_coef, st["accel"]),
            ("x", "v"), ("accel",),
        ))

    def explicit_predict(dt):
        if ctx.nu <= 0:
            st["accel"].fill(0.0)
        add_gravity(st["accel"], st["type"], ctx.nu, gravity)  # eq. (8)
        predict(st["x"], st["v"], st["type"], st["accel"], dt)  # eqs. (8)-(9)

    if rub is not None:
        # wall shear stress on the first fluid layer, split off before the explicit forces (eq. 8)
        phases.append(Phase("wall_friction", lambda dt: rub(st, sim.near, dt), stages["friction"].fields_read(), stages["friction"].writes))
    phases.append(Phase("predict", explicit_predict, ("accel",), ("x", "v", "accel")))

    has_walls = bool((st["type"] != 0).any())
    clearance = num.wall_clearance * num.l0
    patch = wall_patch_radius(num.l0, dim)

    def wall_clearance(dt):
        # keeps every fluid particle clear of the solid surfaces (kinematic no-penetration)
        near = near_list_here()
        enforce_wall_clearance(st["x"], st["v"], st["type"], st["normal"], st["depth"], near.start, near.index,
                               clearance, 2.0 * num.l0, patch)

    if collide is not None:
        # before the PPE, as in Koshizuka's MPS: approaching close pairs are separated
        # before their 1/r^2 terms reach the source and the gradient
        phases.append(Phase("collision", lambda dt: collide(st, near_list_here(), dt), stages["collision"].fields_read(), stages["collision"].writes))

    def pairs_at_r_star(dt):
        # from here to the correction the particles stand at r*: the phases in between
        # need only the pairs within their radii, not the skin (up to half the list)
        list_valid_here()
        widening = min(2.0 * lists["mean_skin"], lists["common"])  # of a typical pair, capped at the reach
        if ((r_max + widening) / r_max) ** dim < PAIR_RATIO_WORTH_DROPPING:
            sim.nbrs_at_r_star, sim.near_at_r_star = sim.nbrs, sim.near
            return
        start, index, near_start, near_index = pairs_within(
            st["x"], sim.nbrs.start, sim.nbrs.index, r_max * PAIR_MARGIN, r_near * PAIR_MARGIN if two else 0.0)
        sim.nbrs_at_r_star = NeighbourList(start, index, r_max * PAIR_MARGIN)
        sim.near_at_r_star = NeighbourList(near_start, near_index, r_near * PAIR_MARGIN) if two else sim.nbrs_at_r_star

    phases.append(Phase("pairs_at_r_star", pairs_at_r_star, ("x",)))
    phases.append(Phase(
        "number_density",  # n* at r*, eq. (5)
        lambda dt: compute_number_density(st["x"], sim.near_at_r_star.start, sim.near_at_r_star.index, ctx.kernel_id,
                                          weight, ctx.re_n, st["n"]),
        ("x",), ("n",),
    ))
    phases.append(Phase("free_surface", lambda dt: detect(st, sim.near_at_r_star), stages["free_surface"].fields_read(),
                        stages["free_surface"].writes))
    phases.append(Phase("ppe_source", lambda dt: fill_source(st, sim.near_at_r_star, dt), stages["ppe_source"].fields_read(),
                        stages["ppe_source"].writes))

    system = {}

    def ppe_matrix(dt):
        for stale in ("A", "b", "rows"):  # the last step's system goes before the new one is built (peak memory)
            system.pop(stale, None)
        row_of = system.get("row_of")
        if row_of is None or row_of.shape[0] != st.n:
            row_of = system["row_of"] = np.empty(st.n, dtype=np.int64)
        rows, particle_of_row = number_unknowns(st["type"], st["surface"], row_of)
        if num.laplacian != "standard":
            indptr, indices, data, rhs = assemble_ppe_corrected(
                st["x"], st["v"], st["type"], st["normal"], row_of, particle_of_row, sim.nbrs_at_r_star.start,
                sim.nbrs_at_r_star.index,
                ctx.kernel_id, weight, ctx.re_lap, lap_coef, ctx.re_grad, dim / ctx.n0_grad, qc / (dt * dt), st["source"], ctx.rho,
                gravity, dt, ctx.n0_lap, num.laplacian == "corrected_limited",
            )
        else:
            indptr, indices, data, rhs = assemble_ppe(
                st["x"], st["v"], st["type"], st["normal"], row_of, particle_of_row, sim.nbrs_at_r_star.start,
                sim.nbrs_at_r_star.index,
                ctx.kernel_id, weight, ctx.re_lap, lap_coef, qc / (dt * dt), st["source"], ctx.rho, gravity, dt, ctx.n0_lap,
            )
        system["A"] = sp.csr_matrix((data, indices, indptr), shape=(rows, rows))
        system["b"] = rhs
        system["rows"] = particle_of_row

    phases.append(Phase("ppe_matrix", ppe_matrix, ("x", "v", "type", "normal", "surface", "source")))

    solver_uses_positions = stages["solver"].uses_positions

    def ppe_solve(dt):
        A, b, rows = system["A"], system["b"], system["rows"]
        x0 = np.empty(rows.shape[0])
        gather_pressure(st["p"], rows, x0)
        result = solve(A, b, x0, st["x"][rows]) if solver_uses_positions else solve(A, b, x0)
        sim.solver_stats.add(result.iterations, result.residual, rows.shape[0], A.nnz, result.threads)
        if not result.converged:
            raise StepFailure(
                "solver",
                f"the PPE solve ({stages['solver'].name}) did not converge: relative residual "
                f"{result.residual:.3g} after {result.iterations} iterations for {rows.shape[0]} unknowns",
            )
        scatter_pressure(result.x, system["row_of"], num.clamp_negative_pressure, st["p"])

    phases.append(Phase("ppe_solve", ppe_solve, (), ("p",)))
    phases.append(Phase("pressure_gradient", lambda dt: gradient(st, sim.near_at_r_star, dt), stages["gradient"].fields_read(),
                        stages["gradient"].writes))

    def pressure_correct(dt):
        pressure_velocity_change(st["grad_p"], st["type"], ctx.rho, dt, st["dv"])  # eq. (11)
        correct(st["x"], st["v"], st["type"], st["dv"], dt)  # eqs. (11)-(12)

    phases.append(Phase("correct", pressure_correct, ("grad_p",), ("x", "v", "dv")))

    if shift is not None:
        phases.append(Phase("shifting", lambda dt: shift(st, near_list_here(), dt), stages["shifting"].fields_read(), stages["shifting"].writes))

    if has_walls:
        phases.append(Phase("wall_clearance", wall_clearance, ("x", "v", "type", "normal", "depth"), ("x", "v")))

    def guards(dt):
        vmax = max_speed(st["v"], st["type"])
        if not math.isfinite(vmax):
            raise StepFailure("correct", "a fluid velocity became NaN or infinite")
        out, first = count_outside(st["x"], st["type"], lo, hi)
        if out and cfg.scene.domain.remove_outside:
            x = st["x"]
            inside = np.all((x >= lo) & (x <= hi), axis=1) | (st["type"] != 0)
            st.keep(inside)
            sim.removed += int((~inside).sum())
        elif out:
            pos = ", ".join(f"{c:.4g}" for c in st["x"][first])
            hint = _long_step_hint(dt, ctx.gravity, ctx.l0) or (
                "; a splash over the walls or out of an open end can be let go with scene.domain.remove_outside: "
                "true (the summary counts what it removes), or the domain made larger")
            raise StepFailure("correct", f"{out} fluid particle(s) left the domain (particle {first} at ({pos}) m)"
                                         f"{hint}")

    phases.append(Phase("guards", guards, ("x", "v")))
    return phases


def _long_step_hint(dt: float, gravity, l0: float) -> str:
    """Where a step of ``dt`` (s) lets a particle fall from rest, g dt^2 / 2, more than
    half of l0 (m): the step was too long to resolve the motion (numerics.dt: 1 s for
    1 ms), which the Courant limit cannot see before the water moves.  '' otherwise."""
    fall = 0.5 * float(np.linalg.norm(gravity)) * dt * dt
    if fall <= 0.5 * l0:
        return ""
    return (f"; this step of dt = {dt:.3g} s lets a particle fall g dt^2/2 = {fall:.3g} m from rest, more than half of "
            f"l0 = {l0:g} m: give a smaller numerics.dt (the Courant limit shortens a step only once the water moves)")


def _gate_motion(sim: Simulation) -> Callable[[float], None]:
    """The phase that puts each gate's particles where the lift has them at the end of
    the step, t + dt, moving at the step's mean lift speed (m/s); the neighbour search
    that follows sees them there."""
    st, gates = sim.state, sim.res.config.scene.gates
    counted_at, members = -1, []

    def move(dt):
        nonlocal counted_at, members
        if counted_at != st.generation:  # removing or adding particles renumbers the walls
            counted_at, members = st.generation, [np.flatnonzero(st["gate"] == k + 1) for k in range(len(gates))]
        x, v, home = st["x"], st["v"], st["x_built"]
        for gate, own in zip(gates, members):
            rise, before = gate.rise_at(sim.t + dt), gate.rise_at(sim.t)
            x[own] = home[own]
            x[own, -1] += rise
            v[own] = 0.0
            v[own, -1] = (rise - before) / dt

    return move

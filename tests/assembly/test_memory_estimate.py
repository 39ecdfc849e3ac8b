"""`mpsframe check`'s memory estimate against what one step really allocates: the
neighbour lists (fluid rows, plus the stages' shorter list in 3D; the estimate is an
upper bound) and the PPE matrix's non-zeros, with the fluid an inflow brings counted."""
from __future__ import annotations

from pathlib import Path

import pytest

from mpsframe.assembly.memory import fluid_lattice_count, fluid_minimum_mib, fluid_state_mib, memory_estimate
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.stages.base import vector_bytes
from mpsframe.stages.solver.cell_multigrid import build_hierarchy
from mpsframe.stages.solver.numba_bicgstab import BICGSTAB_VECTORS

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def _list_bytes(*lists):
    distinct = {id(lst): lst for lst in lists if lst is not None}.values()
    return sum(lst.index.nbytes + lst.start.nbytes for lst in distinct)


def _held_by_the_lists(sim):
    """What the step's lists held at their largest (bytes): the search's pairs twice while
    it copies them out of its buffers, or the lists with the skin beside those at r* and
    the pick's byte per pair; plus the positions and skins the lists were built with (one
    float64 per coordinate and one per particle, pipeline.list_valid_here)."""
    with_skin = _list_bytes(sim.nbrs, sim.near)
    picked = sim.nbrs_at_r_star is not sim.nbrs
    at_r_star = _list_bytes(sim.nbrs_at_r_star, sim.near_at_r_star) + sim.nbrs.index.shape[0] if picked else 0
    return max(2 * with_skin, with_skin + at_r_star) + sim.state.n * (sim.ctx.dim + 1) * 8


@pytest.mark.parametrize("config, overrides", [
    ("collapse2d.yaml", []),
    ("bend90.yaml", ["numerics.l0=0.1"]),
])
def test_estimate_bounds_what_one_step_allocates(config, overrides):
    sim = build_simulation(resolve_file(CONFIGS / config, overrides))
    mem = memory_estimate(sim)
    sim.step(sim.choose_dt())
    lists = _held_by_the_lists(sim)
    # an upper bound: the estimate takes the skin of the fastest flow the domain height
    # allows (sqrt(2 g H)), the step here starts at rest; not an absurd one (measured
    # 1.32 for collapse2d and 1.42 for bend90 at l0 = 0.1 m, since the search's buffers)
    assert 1.0 <= mem["neighbour_list"] / lists < 2.0, (mem["neighbour_list"], lists)
    nnz = sim.solver_stats.nonzeros_last
    # an upper bound too: every fluid particle counted as an unknown with a full
    # neighbourhood; surface particles (P = 0) and thin layers have fewer
    assert 1.0 <= mem["ppe_nnz"] / nnz < 2.5, (mem["ppe_nnz"], nnz)


def test_the_estimate_takes_the_step_the_run_takes():
    """numerics.dt = 0.1 s typed for 0.001 s without a Courant limit: the run still steps
    0.005 s, landing on every gauge sample, and the skin is sized by that step.  Sized by
    dt, the estimate said 450 MiB of neighbour list (73,820 candidates a particle, a skin
    of 0.756 m) for 800 particles; the viscous limit cuts the step as well."""
    plain = ["numerics.courant=null", "numerics.dt=0.005"]
    typo = ["numerics.courant=null", "numerics.dt=0.1"]
    viscous = ["numerics.courant=null", "numerics.dt=0.1", "physics.nu=1.0", "run.gauge_interval=0.1",
               "outputs=[]"]  # 0.2 l0^2 / nu = 5e-6 s
    tiny = ["numerics.courant=null", "numerics.dt=5e-6"]
    sizes = [memory_estimate(build_simulation(resolve_file(CONFIGS / "collapse2d.yaml", o)))
             for o in (plain, typo, viscous, tiny)]
    assert sizes[1]["skin_m"] == sizes[0]["skin_m"] and sizes[1]["neighbour_list"] == sizes[0]["neighbour_list"]
    assert sizes[2]["skin_m"] == sizes[3]["skin_m"] < sizes[0]["skin_m"]


@pytest.mark.parametrize("config, overrides", [
    ("collapse2d.yaml", []),
    ("bend90.yaml", ["numerics.l0=0.1"]),
])
def test_neighbour_estimate_matches_a_step_at_the_fastest_speed_it_assumes(config, overrides):
    """All the water moving at sqrt(2 g H), the speed the estimate assumes: the step's
    skin is the estimate's, the lists are as long as it says, and the skin is dropped
    at r* (a third list)."""
    sim = build_simulation(resolve_file(CONFIGS / config, overrides))
    mem = memory_estimate(sim)
    fluid = sim.state["type"] == 0
    speed = (2.0 * 9.81 * (sim.res.config.scene.domain.max[-1] - sim.res.config.scene.domain.min[-1])) ** 0.5
    sim.state["v"][fluid, 0] = speed  # along x: the lattice moves as one, its pairs stay
    sim.step(sim.choose_dt())
    assert sim.nbrs.radius - max(sim.ctx.re_n, sim.ctx.re_grad, sim.ctx.re_lap) == pytest.approx(mem["skin_m"], rel=0.02)
    assert sim.nbrs_at_r_star is not sim.nbrs
    lists = _held_by_the_lists(sim)
    # every fluid particle counted with a full lattice neighbourhood (the surface's are
    # fewer): 1.03 and 1.05 of what the step built
    assert 1.0 <= mem["neighbour_list"] / lists < 1.3, (mem["neighbour_list"], lists)


def _ppe_system(sim):
    """The PPE matrix and the particles of its rows that the step just solved."""
    solve = next(p for p in sim.phases if p.name == "ppe_solve")
    system = next(c.cell_contents for c in solve.run.__closure__
                  if isinstance(c.cell_contents, dict) and "A" in c.cell_contents)
    return system["A"], system["rows"]


@pytest.mark.parametrize("config, overrides", [
    ("bend90.yaml", ["numerics.l0=0.1"]),
    ("cadam2d.yaml", ["numerics.l0=0.05"]),
])
def test_multigrid_workspace_estimate_bounds_the_hierarchy_it_builds(config, overrides):
    sim = build_simulation(resolve_file(CONFIGS / config, overrides))
    assert sim.res.stages["solver"].name == "pbicgstab_multigrid"
    sim.step(sim.choose_dt())
    A, rows = _ppe_system(sim)
    params = sim.res.stages["solver"].params
    h = build_hierarchy(A.indptr, A.indices, A.data, sim.state["x"][rows], params.cell * sim.ctx.l0, params.max_coarse)
    assert h.row_off.shape[0] >= 4  # at least two coarse levels: the estimate's level sizes are exercised
    built = sum(a.nbytes for a in h) + 3 * 8 * int(h.row_off[-1])  # + the V-cycle's three work vectors
    actual = built + vector_bytes(BICGSTAB_VECTORS, A.shape[0])
    estimate = memory_estimate(sim)["solver_workspace"]
    # an upper bound (every fluid particle an unknown, full-lattice aggregates and stencils),
    # measured 1.09-1.27 of the hierarchy alone; not a loose one
    assert 1.0 <= estimate / actual < 1.5, (estimate, actual)


def test_gmres_workspace_grows_with_its_restart_and_enters_the_total():
    def estimate(restart):
        sim = build_simulation(resolve_file(CONFIGS / "bend90.yaml", [
            "numerics.l0=0.1", f"numerics.stages.solver={{type: gmres, restart: {restart}}}"]))
        return memory_estimate(sim), int((sim.state["type"] == 0).sum())

    (small, fluid), (large, _) = estimate(10), estimate(100)
    assert large["ppe_nnz"] == small["ppe_nnz"]
    more = large["solver_workspace"] - small["solver_workspace"]
    assert more >= 90 * 8 * fluid  # the Krylov basis: 90 more float64 vectors, one entry per fluid row
    assert large["total"] - small["total"] == more


def test_check_warns_when_the_estimate_exceeds_the_memory_this_machine_has(monkeypatch):
    from mpsframe.assembly import inspect as views
    from mpsframe.assembly.memory import MIB, RUNTIME_BASELINE_MIB, first_run_extra_mib

    res = resolve_file(CONFIGS / "collapse2d.yaml", [])
    sim = build_simulation(res)
    need = memory_estimate(sim)["total"] / MIB + RUNTIME_BASELINE_MIB
    monkeypatch.setattr(views, "memory_for_this_run_mib", lambda: 0.5 * need)
    assert "\nwarning    this run needs about" in views.check_report(res, sim)
    assert "may be killed for lack of memory. A larger numerics.l0" in views.check_report(res, sim)
    # the suite starts no helper (MPSFRAME_COMPILE_AHEAD=0): a first run's own compilations only
    extra = first_run_extra_mib(False)
    monkeypatch.setattr(views, "memory_for_this_run_mib", lambda: need + 0.5 * extra)
    report = views.check_report(res, sim)
    assert "where numba's cache lacks the scene's kernels" in report.split("\nwarning    ")[1]
    monkeypatch.setattr(views, "memory_for_this_run_mib", lambda: need + extra + 1.0)
    report = views.check_report(res, sim)
    assert "warning" not in report
    assert f"\nfirst run  where numba's cache lacks the scene's kernels, compiling them holds up to about {extra:.0f} MiB" in report


def test_the_helper_fits_only_where_the_run_and_it_both_fit():
    from mpsframe.assembly.memory import COMPILE_HELPER_MIB, MIB, RUNTIME_BASELINE_MIB, first_run_extra_mib, helper_fits

    sim = build_simulation(resolve_file(CONFIGS / "collapse2d.yaml", []))
    mem = memory_estimate(sim)
    both = mem["total"] / MIB + RUNTIME_BASELINE_MIB + first_run_extra_mib(True)
    assert first_run_extra_mib(True) == first_run_extra_mib(False) + COMPILE_HELPER_MIB
    assert helper_fits(sim, both, mem) and not helper_fits(sim, both - 1.0, mem)
    assert helper_fits(sim, None, mem)  # unknown: the helper may start


def test_the_skin_is_the_courant_limited_one_where_the_limit_binds():
    def skin(dt):
        sim = build_simulation(resolve_file(CONFIGS / "bend90.yaml", ["numerics.l0=0.1", f"numerics.dt={dt}"]))
        return memory_estimate(sim)["skin_m"]

    # bend90 (courant 0.3, 0.8 m high): at 4 m/s the limit cuts dt to 7.6 ms, and the
    # step's skin 2 dt (u + g dt) is then 0.6 l0 (plus the gravity term), whatever dt was asked
    assert skin(0.05) == pytest.approx(skin(0.5), rel=1e-12)
    assert 0.6 * 0.1 < skin(0.05) < 0.62 * 0.1
    assert skin(0.002) < skin(0.05)  # below the limit dt itself sets it


def test_without_gravity_the_skin_is_nil_and_the_estimate_finite():
    """physics.gravity = 0 (a scene of its own initial velocities): no flow speed from the
    domain's height, so no Courant cut of dt; this divided by zero, a traceback in check."""
    sim = build_simulation(resolve_file(CONFIGS / "collapse2d.yaml", ["physics.gravity=[0.0, 0.0]"]))
    mem = memory_estimate(sim)
    assert mem["skin_m"] == 0.0
    assert 0.0 < mem["neighbour_list"] < float("inf")


def test_the_estimate_counts_the_fluid_an_inflow_brings():
    """configs/weir2d.yaml starts with 2,000 fluid particles and takes 0.05 m^2/s for
    18 s: 9,000 more by its end time, which the estimate's PPE rows count (no outlet)."""
    from mpsframe.assembly.memory import particles_entering
    from mpsframe.core.lattice import stencil_offsets

    sim = build_simulation(resolve_file(CONFIGS / "weir2d.yaml", ["numerics.l0=0.02"]))
    assert particles_entering(sim) == 2_250  # 0.9 m^2 / (0.02 m)^2
    fluid = int((sim.state["type"] == 0).sum())
    stencil = len(stencil_offsets(2, 0.02, sim.ctx.re_lap))
    assert memory_estimate(sim)["ppe_nnz"] == (fluid + 2_250) * (1 + stencil)


def test_the_fluid_an_inflow_brings_is_at_most_what_the_domain_holds():
    """A discharge a million times weir2d's (a unit slip) brought 4.5e9 particles into the
    estimate and a warning of terabytes; the domain's lattice holds at most its sites
    less the fluid at the start, the rest having left through an open end."""
    from mpsframe.assembly.memory import particles_entering
    from mpsframe.core.lattice import stencil_offsets

    sim = build_simulation(resolve_file(CONFIGS / "weir2d.yaml", ["numerics.l0=0.02",
                                                                   "scene.inflows.0.discharge=50000.0"]))
    domain = sim.res.config.scene.domain
    sites = round((domain.max[0] - domain.min[0]) / 0.02) * round((domain.max[1] - domain.min[1]) / 0.02)
    fluid = int((sim.state["type"] == 0).sum())
    assert particles_entering(sim) == sites - fluid
    stencil = len(stencil_offsets(2, 0.02, sim.ctx.re_lap))
    assert memory_estimate(sim)["ppe_nnz"] == sites * (1 + stencil)  # every site of the domain a row


def test_sink_frames_are_the_copies_the_solver_hands_the_outputs(monkeypatch):
    """The estimate's frame is what Outputs.emit copies for the sinks: the particle fields
    the outputs take, once per step for every sink due then."""
    from mpsframe.assembly.memory import MIB
    from mpsframe.assembly.outputs import Outputs
    from mpsframe.sinks.base import SinkHost

    outputs = "[{type: snapshots_npz, every_s: 0.1}, {type: vtk, every_s: 0.1, extra_fields: [n]}]"
    res = resolve_file(CONFIGS / "collapse2d.yaml", [f"outputs={outputs}"])
    sim = build_simulation(res)
    mem = memory_estimate(sim)
    handed = []
    monkeypatch.setattr(SinkHost, "submit", lambda host, frame: handed.append(frame))
    Outputs(sim, res).emit(wall=0.0, final=True)
    copies = {id(a): a.nbytes for fr in handed for k, a in fr.fields.items() if k in sim.state.arrays}
    assert len(handed) == 2 + 1  # the two sinks and the gauge series collapse2d adds
    assert mem["sink_frame"] == pytest.approx(sum(copies.values()), rel=1e-12)
    assert mem["sink_frames"] == 2 * mem["sink_frame"] and mem["sink_frames_worst"] > mem["sink_frames"]
    bare = memory_estimate(build_simulation(resolve_file(CONFIGS / "collapse2d.yaml", ["outputs=[]"])))
    assert mem["total"] - bare["total"] == pytest.approx(mem["sink_frames"], rel=1e-12)
    assert bare["sink_frame"] == 0.0 and mem["sink_frame"] / MIB > 0


@pytest.mark.parametrize("config, overrides", [
    ("collapse2d.yaml", []),
    ("cadam2d.yaml", ["numerics.l0=0.05"]),
    ("bend90.yaml", ["numerics.l0=0.1"]),
])
def test_the_fluid_count_before_the_build_is_the_lattices(config, overrides):
    """What the refusal of a far too small l0 counts before any lattice exists (the fluid
    blocks' volume over l0^D) against the fluid the lattice builds, and the state it sizes
    against the arrays the run holds for that fluid."""
    sim = build_simulation(resolve_file(CONFIGS / config, overrides))
    scene, l0 = sim.res.config.scene, sim.res.config.numerics.l0
    built = sim.particles.counts()["fluid"]
    assert fluid_lattice_count(scene, l0) == pytest.approx(built, rel=0.05)
    held = sum(a.nbytes for a in sim.state.arrays.values()) * built / sim.state.n / 2**20
    assert fluid_state_mib(scene, l0) * built / fluid_lattice_count(scene, l0) <= held


@pytest.mark.parametrize("config, overrides", [
    ("collapse2d.yaml", []),
    ("cadam2d.yaml", ["numerics.l0=0.05"]),
    ("bend90.yaml", ["numerics.l0=0.1"]),
    ("building3d.yaml", ["numerics.l0=0.1"]),
])
def test_the_minimum_before_the_build_is_less_than_a_step_holds(config, overrides):
    """The refusal of a too small l0 (resolve._check_lattice_fits) counts, before any
    lattice exists, the fluid's state, one list without a skin and a PPE row each: a step
    holds more (the walls, the skin, the search's copy; surface particles, with fewer
    pairs and no row, are what could make it hold less), so it refuses no run that fits.
    Measured 1.9-3.0 times the minimum for these scenes; not a uselessly low one."""
    sim = build_simulation(resolve_file(CONFIGS / config, overrides))
    cfg = sim.res.config
    built = sim.particles.counts()["fluid"]
    sim.step(sim.choose_dt())
    A, _ = _ppe_system(sim)
    held = (sum(a.nbytes for a in sim.state.arrays.values()) + _held_by_the_lists(sim)
            + A.data.nbytes + A.indices.nbytes + A.indptr.nbytes) / 2**20
    minimum = fluid_minimum_mib(cfg) * built / fluid_lattice_count(cfg.scene, cfg.numerics.l0)
    assert fluid_state_mib(cfg.scene, cfg.numerics.l0) < fluid_minimum_mib(cfg)
    assert 1.0 <= held / minimum < 4.0, (held, minimum)


def test_an_l0_whose_lists_cannot_fit_is_refused_before_the_build(monkeypatch):
    """An l0 whose fluid state would fit but whose neighbour lists and PPE could not is
    refused at resolve with the key and the two sizes; the l0 at which they fit is not."""
    from mpsframe.assembly import resolve as resolving
    from mpsframe.config import ConfigError

    fine = resolve_file(CONFIGS / "bend90.yaml", ["numerics.l0=0.05"]).config
    state, minimum = fluid_state_mib(fine.scene, 0.05), fluid_minimum_mib(fine)
    monkeypatch.setattr(resolving, "memory_for_this_run_mib", lambda: 0.5 * (state + minimum))
    with pytest.raises(ConfigError) as refused:
        resolve_file(CONFIGS / "bend90.yaml", ["numerics.l0=0.05"])
    message = str(refused.value)
    assert "numerics.l0 (from --set 'numerics.l0=0.05')" in message
    assert "whose state, neighbour lists and pressure equation take at least" in message
    monkeypatch.setattr(resolving, "memory_for_this_run_mib", lambda: 1.01 * minimum)
    resolve_file(CONFIGS / "bend90.yaml", ["numerics.l0=0.05"])

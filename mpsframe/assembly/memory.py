"""What a run will hold in memory (bytes; MiB where named so), estimated before it starts
from the lattice and the chosen stages, and what this machine has for it.  ``mpsframe
check`` prints the estimate; a run warns when it will not fit."""
from __future__ import annotations

import math
import os
from typing import Mapping

import numpy as np

MIB = 1024.0 * 1024.0
NEIGHBOUR_INDEX_BYTES = 4  # int32 entries of the CSR neighbour list (core/neighbours.py)
PPE_ENTRY_BYTES = 12  # float64 value + int32 column index per CSR non-zero
# what a run's process holds besides the scene (Python, numpy, scipy, numba and the compiled
# kernels): 192-206 MiB peak resident for collapse2d and bend90 at l0 = 0.1 m (twenty-first session)
RUNTIME_BASELINE_MIB = 200
# what a first run holds beyond that while numba compiles the kernels its cache lacks: the
# run's peak over a warm run's was 255-386 MiB compiling alone and 161-313 MiB with the
# compile-ahead helper beside it, the helper's own peak 361-510 MiB (collapse2d, cadam2d,
# bend90 and building3d at l0 = 0.08 m, empty NUMBA_CACHE_DIR, one step; thirty-seventh
# session, docs/figures/bench_first_run_memory.json)
FIRST_RUN_COMPILE_MIB = 400
COMPILE_HELPER_MIB = 520


def fluid_lattice_count(scene, l0: float) -> float:
    """About how many fluid particles the lattice puts in ``scene``'s fluid blocks at
    spacing ``l0`` (m): their volume over l0^D, before any is built (a block's part inside
    a solid is counted too, and an inflow's water is not; a block lies inside the domain,
    config/models.py)."""
    volume = sum(float(np.prod(np.subtract(block.max, block.min))) for block in scene.fluid)
    return volume / l0 ** scene.dimension


def fluid_state_mib(scene, l0: float) -> float:
    """What the fluid particles' state holds at the least (MiB): the arrays every particle
    has from the start (x, v and normal, D float64 each; p and depth, float64; type, int8;
    core/state.py), for :func:`fluid_lattice_count` particles."""
    return fluid_lattice_count(scene, l0) * (8.0 * (3 * scene.dimension + 2) + 1.0) / MIB


def fluid_minimum_mib(cfg) -> float:
    """What the fluid particles of ``cfg``'s scene hold at the least once a step has run
    (MiB), before any is built: their state (:func:`fluid_state_mib`), one neighbour list
    at the pipeline's largest radius without a skin (4 B per lattice neighbour), and a PPE
    row each with its Laplacian stencil (12 B per non-zero), every particle counted with a
    full lattice neighbourhood.  Left out: the wall particles, the skin, the search's second
    copy of its pairs, the solver's workspace and the outputs' frames; a step of the
    shipped configs holds 1.8-3.0 times this (tests/assembly/test_memory_estimate.py), so
    a run this exceeds the machine's memory cannot fit."""
    from mpsframe.assembly.context import scene_context
    from mpsframe.assembly.pipeline import list_radii
    from mpsframe.core.lattice import stencil_offsets

    scene, l0 = cfg.scene, cfg.numerics.l0
    ctx = scene_context(cfg)
    r_max = list_radii(ctx)[0]
    listed = len(stencil_offsets(scene.dimension, l0, r_max)) * NEIGHBOUR_INDEX_BYTES
    ppe_row = (1 + len(stencil_offsets(scene.dimension, l0, ctx.re_lap))) * PPE_ENTRY_BYTES
    return fluid_state_mib(scene, l0) + fluid_lattice_count(scene, l0) * (listed + ppe_row) / MIB


def helper_fits(sim, have_mib: float | None, mem: Mapping[str, float] | None = None) -> bool:
    """Whether a first run of ``sim`` and its compile-ahead helper fit in ``have_mib``
    together (True where that is unknown): a run starts no helper where they would not."""
    return have_mib is None or _need_mib(sim, mem) + first_run_extra_mib(True) <= have_mib


def first_run_extra_mib(helper: bool) -> float:
    """What a run holds beyond the estimate while it compiles the kernels numba's cache
    lacks (MiB): its own compilations, and the helper process's when one starts."""
    return FIRST_RUN_COMPILE_MIB + (COMPILE_HELPER_MIB if helper else 0)


def memory_estimate(sim) -> dict[str, float]:
    """Bytes of the particle arrays, the neighbour list, the PPE matrix and the solver's
    workspace (estimates).

    Neighbour lists (rows for fluid particles only): fluid x (lattice points within the
    largest radius + skin) x 4 B, plus the stages' list restricted to their radii where
    it is shorter, and both again without the skin; the skin taken as the pipeline's
    common one, 2 dt (u + g dt) with u = sqrt(2 g H) for the domain height H, and dt cut
    as the run cuts it: by the viscous limit, the shortest output interval and the Courant
    limit at that speed (a skin per particle gives shorter lists, down to
    half in a developed 3D flow); the search's buffers, which hold the lists a second time
    while it copies them out; the positions the list was built at and the skins.  PPE
    matrix: fluid rows x (1 + lattice points within re_laplacian) x 12 B (wall particles
    carry no unknown).  Solver workspace: what the chosen solver stage says one solve of
    that size allocates (its vectors, a multigrid hierarchy; ``Stage.workspace_bytes``).
    Sink frames: the copies of the particle fields the outputs take, two of them (one a
    sink writes while the solver hands over the next; ``sink_frames_worst`` is every
    sink's queue full, when a sink falls behind).
    With inflows, the fluid they bring by run.end_time is counted as if none left."""
    from mpsframe.assembly.implied_sinks import output_intervals
    from mpsframe.assembly.pipeline import list_radii, viscous_dt_limit
    from mpsframe.core.lattice import stencil_offsets

    ctx, cfg = sim.ctx, sim.res.config
    entering = particles_entering(sim)  # inflows: the fluid they bring by the end (no outlet counted)
    n = sim.state.n + entering
    arrays = sum(a.nbytes for a in sim.state.arrays.values()) * n / max(sim.state.n, 1)
    g = float(math.sqrt(sum(c * c for c in cfg.physics.gravity)))
    height = cfg.scene.domain.max[-1] - cfg.scene.domain.min[-1]
    speed = math.sqrt(2.0 * g * height)  # the fastest flow the domain's height allows (m/s)
    dt = min([cfg.numerics.dt, viscous_dt_limit(cfg.numerics.l0, ctx.nu)]  # the longest step the run takes
             + [every for _, every in output_intervals(cfg, sim.res.sinks)])  # it lands on each output's time
    if cfg.numerics.courant is not None and speed > 0:  # as choose_dt cuts it at that speed (none without gravity)
        dt = min(dt, cfg.numerics.courant * cfg.numerics.l0 / speed)
    skin = 2.0 * dt * (speed + g * dt)
    r_max, r_near, two = list_radii(ctx)  # the pipeline's lists
    per_particle = len(stencil_offsets(ctx.dim, ctx.l0, r_max + skin))
    counts = sim.particles.counts()
    rows = counts["fluid"] + entering
    with_skin = rows * per_particle * NEIGHBOUR_INDEX_BYTES + (n + 1) * 8
    if two:
        with_skin += rows * len(stencil_offsets(ctx.dim, ctx.l0, r_near + skin)) * NEIGHBOUR_INDEX_BYTES + (n + 1) * 8
    # the same lists without the skin, from the collision to the correction (pipeline.pairs_at_r_star),
    # and the byte per pair of the skin list that picks them
    at_r_star = rows * len(stencil_offsets(ctx.dim, ctx.l0, r_max)) * NEIGHBOUR_INDEX_BYTES + (n + 1) * 8
    if two:
        at_r_star += rows * len(stencil_offsets(ctx.dim, ctx.l0, r_near)) * NEIGHBOUR_INDEX_BYTES + (n + 1) * 8
    # the search holds its pairs twice while it copies them from its chunks' buffers to the lists
    nbr = max(2 * with_skin, with_skin + at_r_star + rows * per_particle)
    nbr += n * (ctx.dim + 1) * 8  # where the list was built and each particle's skin (pipeline.list_valid_here)
    nnz = rows * (1 + len(stencil_offsets(ctx.dim, ctx.l0, ctx.re_lap)))
    ppe = nnz * PPE_ENTRY_BYTES + (rows + 1) * 4 + 3 * rows * 8
    solver = int(sim.res.stages["solver"].workspace_bytes(ctx, rows, nnz))
    frame, worst = sink_frame_bytes(sim, n)
    return {"particle_arrays": arrays, "neighbour_list": nbr, "neighbours_per_particle": per_particle,
            "skin_m": skin, "ppe_nnz": nnz, "ppe_matrix": ppe, "solver_workspace": solver,
            "sink_frame": frame, "sink_frames": 2 * frame, "sink_frames_worst": worst,
            "total": arrays + nbr + ppe + solver + 2 * frame}


def sink_frame_bytes(sim, n: int) -> tuple[float, float]:
    """Bytes of one frame of the particle fields the outputs take (the solver copies them
    for the sinks, assembly/outputs.py), for ``n`` particles; and of every sink's queue
    full (``queue_size`` frames waiting and one being written, each its own copy)."""
    state = sim.state
    per_field = {k: a.nbytes / max(state.n, 1) * n for k, a in state.arrays.items()}
    wanted = [frozenset(s.fields_wanted()) & per_field.keys() for s in sim.res.sinks]
    frame = sum(per_field[k] for k in frozenset().union(*wanted)) if wanted else 0.0
    worst = sum((s.queue_size + 1) * sum(per_field[k] for k in w) for s, w in zip(sim.res.sinks, wanted))
    return float(frame), float(worst)


def particles_entering(sim) -> int:
    """Fluid particles the scene's inflows bring from run.start_time to run.end_time, at
    most what the domain's lattice holds besides the fluid at the start: the water beyond
    that has left through an open end, or stopped the run (a discharge of 1e9 m^2/s was
    counted as 1.5e14 particles, a warning of 1e11 MiB)."""
    cfg = sim.res.config
    run, domain, l0 = cfg.run, cfg.scene.domain, cfg.numerics.l0
    total = 0.0
    for f, b in zip(cfg.scene.inflows, sim.particles.inflows):
        total += (f.volume_by(run.end_time, b.area) - f.volume_by(run.start_time, b.area)) / b.l0 ** sim.ctx.dim
    room = math.prod(int((hi - lo) / l0 + 1e-9) for lo, hi in zip(domain.min, domain.max)) - sim.particles.counts()["fluid"]
    return int(math.ceil(min(total, max(room, 0))))


def memory_for_this_run_mib() -> float | None:
    """What this process may grow to without swapping (MiB): what it holds now plus the
    system's MemAvailable (Linux /proc); None where unknown."""
    try:
        with open("/proc/meminfo") as fh:
            available_kib = next(int(line.split()[1]) for line in fh if line.startswith("MemAvailable:"))
        with open("/proc/self/statm") as fh:
            resident_pages = int(fh.read().split()[1])
    except (OSError, ValueError, IndexError, StopIteration):
        return None
    return available_kib / 1024.0 + resident_pages * os.sysconf("SC_PAGE_SIZE") / (1024.0 * 1024.0)


def _need_mib(sim, mem: Mapping[str, float] | None) -> float:
    """What a warm run of ``sim`` holds (MiB): the estimate (``mem``, computed when not
    given) plus Python and numba."""
    return (mem or memory_estimate(sim))["total"] / MIB + RUNTIME_BASELINE_MIB


def resident_peak_mib(pid: int | str = "self") -> float | None:
    """The peak resident size (MiB) of process ``pid`` since it started its program: VmHWM
    of /proc (Linux; None elsewhere or once it has ended).  Unlike getrusage's ru_maxrss,
    a child's does not start from its parent's size at the fork."""
    try:
        with open(f"/proc/{pid}/status") as fh:
            kib = next(int(line.split()[1]) for line in fh if line.startswith("VmHWM:"))
    except (OSError, ValueError, IndexError, StopIteration):
        return None
    return kib / 1024.0


def memory_warning(sim, have_mib: float | None, mem: Mapping[str, float] | None = None,
                   first_run_mib: float = 0.0) -> str | None:
    """A warning when ``mpsframe check``'s estimate for ``sim`` (``mem``, computed when not
    given) exceeds ``have_mib``, or would with ``first_run_mib`` more (what compiling takes
    where numba's cache lacks the kernels: :func:`first_run_extra_mib`)."""
    if have_mib is None:
        return None
    need = _need_mib(sim, mem)
    if need > have_mib:
        return (f"this run needs about {need:,.0f} MiB ('mpsframe check' estimates it, Python and numba included) "
                f"and this machine has {have_mib:,.0f} MiB for it: it may be killed for lack of memory. A larger "
                f"numerics.l0 needs less: the particles go as l0^-{sim.ctx.dim}.")
    if need + first_run_mib > have_mib:
        return (f"this run needs about {need:,.0f} MiB, and this machine has {have_mib:,.0f} MiB for it; but where "
                f"numba's cache lacks the scene's kernels (the first run of these stages here), compiling them "
                f"takes up to {first_run_mib:,.0f} MiB more for its first step, and the run may be killed for lack "
                f"of memory. A first run at a larger numerics.l0 compiles the same kernels in less memory, and "
                f"they serve every l0.")
    return None

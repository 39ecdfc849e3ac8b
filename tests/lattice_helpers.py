"""Tiny particle lattices and build contexts for the tests of the numerical layers
(tests/core, tests/stages, tests/geometry).

Importable as ``import lattice_helpers`` (pytest puts ``tests/`` on ``sys.path`` through
``tests/conftest.py``).  Everything here is independent of the config and assembly layers:
a :class:`~mpsframe.stages.base.BuildContext` is built by hand from the lattice constants
of :mod:`mpsframe.core.lattice`.

Lattice points sit at ``(i + 1/2) l0`` like the points of ``build_particles``; ``idx`` is
the integer index of each point, so "how many layers inside the block" is an exact integer.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from mpsframe.core.lattice import laplacian_lambda, number_density0
from mpsframe.core.neighbours import build_neighbour_list
from mpsframe.core.state import NeighbourList, ParticleState
from mpsframe.stages.base import BuildContext
from mpsframe.stages.registry import REGISTRIES

L0 = 0.02  # m, the paper's spacing
RHO = 1000.0
NU = 1.01e-6
DT = 0.002
RE_N = 2.1  # in l0
RE_GRAD = 2.1
RE_LAP = {2: 4.0, 3: 3.1}
#: the tiny lattices of the brief: 2D 30 x 30, 3D 12 x 12 x 12
SHAPE = {2: (30, 30), 3: (12, 12, 12)}
DEFAULT_KERNEL = "singularity_free"


def names(kind: str) -> list[str]:
    """Names registered for a stage kind (built-ins and entry points) at collection time."""
    return REGISTRIES[kind].names()


def gravity(dim: int) -> np.ndarray:
    g = np.zeros(dim)
    g[-1] = -9.8
    return g


def bare_context(dim: int = 2, l0: float = L0) -> BuildContext:
    """A context without kernel, as the kernel stage itself is built."""
    return BuildContext(dim=dim, l0=l0, rho=RHO, nu=NU, gravity=gravity(dim), re_n=RE_N * l0,
                        re_grad=RE_GRAD * l0, re_lap=RE_LAP[dim] * l0)


def weight_of(name: str, dim: int = 2):
    """The compiled weight ``W(r, re)`` of the registered kernel ``name``."""
    return REGISTRIES["kernel"].get(name)().build(bare_context(dim))


def make_context(dim: int, kernel: str = DEFAULT_KERNEL, l0: float = L0, re_n: float = RE_N,
                 re_grad: float = RE_GRAD, re_lap: float | None = None) -> BuildContext:
    """A full BuildContext (radii given in l0) with its lattice constants."""
    re_lap = RE_LAP[dim] if re_lap is None else re_lap
    w = weight_of(kernel, dim)
    rn, rg, rl = re_n * l0, re_grad * l0, re_lap * l0
    return BuildContext(
        dim=dim, l0=l0, rho=RHO, nu=NU, gravity=gravity(dim), re_n=rn, re_grad=rg, re_lap=rl, kernel=w,
        n0=number_density0(dim, l0, rn, w), n0_grad=number_density0(dim, l0, rg, w),
        n0_lap=number_density0(dim, l0, rl, w), lam=laplacian_lambda(dim, l0, rl, w),
    )


def block(shape, l0: float = L0, origin=None):
    """Points of a resting rectangular block of ``shape`` (per axis) lattice cells.

    Returns ``(x, idx)``: positions (N, D) at ``origin + (idx + 1/2) l0`` and the integer
    indices (N, D)."""
    shape = tuple(int(s) for s in shape)
    grids = np.meshgrid(*[np.arange(s) for s in shape], indexing="ij")
    idx = np.stack([g.ravel() for g in grids], axis=1)
    origin = np.zeros(len(shape)) if origin is None else np.asarray(origin, float)
    x = origin + (idx + 0.5) * l0
    return np.ascontiguousarray(x), idx


def layers_inside(idx, shape) -> np.ndarray:
    """For each point, the number of whole layers between it and the nearest block face
    (0 = on the boundary layer)."""
    shape = np.asarray(shape)
    return np.minimum(idx, shape - 1 - idx).min(axis=1)


def depth_below_top(idx, shape) -> np.ndarray:
    """Layers between a point and the top (last axis) face: 0 on the top layer."""
    return shape[-1] - 1 - idx[:, -1]


def layers_for(re_in_l0: float) -> int:
    """Layers a particle must be inside a block for its full stencil of radius re to be
    present (largest lattice offset component below re)."""
    return int(math.ceil(re_in_l0)) - 1 if float(re_in_l0).is_integer() else int(math.floor(re_in_l0))


def state_of(x, ptype=None, v=None, normal=None, fields=()) -> ParticleState:
    n = x.shape[0]
    ptype = np.zeros(n, np.int8) if ptype is None else ptype
    st = ParticleState.from_arrays(x, ptype, v, normal)
    st.ensure(list(fields))
    return st


def neighbours(x, radius: float) -> NeighbourList:
    start, index = build_neighbour_list(np.ascontiguousarray(x, dtype=np.float64), float(radius))
    return NeighbourList(start, index, float(radius))


def max_radius(ctx: BuildContext) -> float:
    return max(ctx.re_n, ctx.re_grad, ctx.re_lap) * (1 + 1e-9)


def lattice_offsets(dim: int, re_in_l0: float, upper_only: bool = False, lower_half: bool = False):
    """Integer lattice offsets k != 0 with |k| < re (in l0), enumerated with plain Python —
    independent of :func:`mpsframe.core.lattice.stencil_offsets`.  ``upper_only``: only
    offsets with a positive last component; ``lower_half``: only non-positive last."""
    m = int(math.ceil(re_in_l0))
    out = []
    ranges = [range(-m, m + 1)] * dim
    for k in itertools.product(*ranges):
        r2 = sum(c * c for c in k)
        if r2 == 0 or r2 >= re_in_l0 * re_in_l0:
            continue
        if upper_only and k[-1] <= 0:
            continue
        if lower_half and k[-1] > 0:
            continue
        out.append(k)
    return np.array(out, dtype=np.float64)


def call_assemble_ppe(x, v, ptype, normal, row_of, particle_of_row, nbrs, weight, re, coef, diag_extra, source, rho, g, dt, n0):
    """``assemble_ppe`` with the trailing ``n0`` (reference number density at ``re``, used for
    the floor of the diagonal) passed only where the function takes it."""
    import inspect

    from mpsframe.core.kernels import kernel_id_of
    from mpsframe.core.ppe import assemble_ppe

    fn = getattr(assemble_ppe, "py_func", assemble_ppe)
    args = [x, v, ptype, normal, row_of, particle_of_row, nbrs.start, nbrs.index, kernel_id_of(weight), weight, float(re), float(coef),
            float(diag_extra), source, float(rho), np.asarray(g, float), float(dt)]
    if "n0" in inspect.signature(fn).parameters:
        args.append(float(n0))
    return assemble_ppe(*args)


def ppe_takes_n0() -> bool:
    import inspect

    from mpsframe.core.ppe import assemble_ppe

    return "n0" in inspect.signature(getattr(assemble_ppe, "py_func", assemble_ppe)).parameters


def reference_case(kernel: str, dim: int, gradients=None) -> dict[str, np.ndarray]:
    """A tiny jittered block of fluid on a floor of wall particles, and every operator of
    the core and every registered gradient stage evaluated on it.  Run both compiled and
    under ``NUMBA_DISABLE_JIT=1`` (the reference path of DESIGN §3) and compared."""
    from mpsframe.core.operators import compute_asymmetry, compute_divergence, compute_laplacian_vector, compute_number_density
    from mpsframe.core.ppe import number_unknowns

    ctx = make_context(dim, kernel)
    shape = (8, 7) if dim == 2 else (5, 5, 4)
    xf, idx = block(shape)
    xw, _ = block(shape[:-1] + (2,), origin=[0.0] * (dim - 1) + [-2 * ctx.l0])
    rng = np.random.default_rng(123)
    xf = xf + rng.uniform(-0.1, 0.1, xf.shape) * ctx.l0
    x = np.ascontiguousarray(np.vstack([xf, xw]))
    n = x.shape[0]
    ptype = np.r_[np.zeros(len(xf), np.int8), np.ones(len(xw), np.int8)]
    normal = np.zeros_like(x)
    normal[ptype == 1, -1] = 1.0
    v = np.ascontiguousarray(rng.normal(0, 0.1, x.shape) * (ptype == 0)[:, None])
    p = np.ascontiguousarray(rng.uniform(0, 2000.0, n) * (ptype == 0))
    nb = neighbours(x, max_radius(ctx))
    out: dict[str, np.ndarray] = {"start": nb.start.copy(), "index": nb.index.copy()}
    out["n"] = np.zeros(n)
    compute_number_density(x, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_n, out["n"])
    out["lap"] = np.zeros_like(x)
    compute_laplacian_vector(x, v, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_lap, 2 * dim / (ctx.n0_lap * ctx.lam), out["lap"])
    out["div"] = np.zeros(n)
    compute_divergence(x, v, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_grad, dim / ctx.n0_grad, out["div"])
    out["asym"] = np.zeros_like(x)
    compute_asymmetry(x, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_n, dim / ctx.n0, out["asym"])
    for name in names("gradient") if gradients is None else gradients:
        st = state_of(x, ptype=ptype, v=v, normal=normal, fields=["grad_p"])
        st["p"][:] = p
        REGISTRIES["gradient"].get(name)().build(ctx)(st, nb, DT)
        out[f"grad_{name}"] = st["grad_p"].copy()
    surface = np.zeros(n, bool)
    surface[: len(xf)] = idx[:, -1] == shape[-1] - 1
    row_of = np.empty(n, np.int64)
    rows, por = number_unknowns(ptype, surface, row_of)
    indptr, indices, data, rhs = call_assemble_ppe(x, v, ptype, normal, row_of, por, nb, ctx.kernel, ctx.re_lap,
                                                   2 * dim / (ctx.n0_lap * ctx.lam), 0.25, p * 10.0, ctx.rho, ctx.gravity, DT,
                                                   ctx.n0_lap)
    out.update(ppe_indptr=np.asarray(indptr), ppe_indices=np.asarray(indices), ppe_data=np.asarray(data), ppe_rhs=np.asarray(rhs))
    out["constants"] = np.array([ctx.n0, ctx.n0_grad, ctx.n0_lap, ctx.lam])
    return out


def save_reference_cases(path: str, kernels, gradients) -> None:
    """The given kernels x dims of :func:`reference_case` into one .npz (keys kernel/dim/name)."""
    arrays = {}
    for kernel in kernels:
        for dim in (2, 3):
            for key, val in reference_case(kernel, dim, gradients).items():
                arrays[f"{kernel}/{dim}/{key}"] = val
    np.savez(path, **arrays)

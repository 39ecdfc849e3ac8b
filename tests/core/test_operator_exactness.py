"""Exactness of the MPS operators on a resting lattice (mpsframe.core.operators, .ppe):

- number density (eq. 5): n0 in the interior, n0 minus the missing upper half-stencil on
  the top layer;
- Laplacian (eq. 6) of |x|^2 is 2D in the interior, both through the viscosity operator
  and through the rows of the PPE matrix;
- the divergence model gives tr(A) for u = A x in the interior;
- the PPE matrix equals an independent dense assembly of its docstring formula.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial.distance import cdist

import lattice_helpers as H
from mpsframe.core.boundary import wall_pressure_offset
from mpsframe.core.fields import FLUID, WALL
from mpsframe.core.operators import compute_divergence, compute_laplacian_vector, compute_number_density
from mpsframe.core.ppe import number_unknowns, scatter_pressure

KERNELS = H.names("kernel")
DIMS = [2, 3]


def _setup(dim, kernel=H.DEFAULT_KERNEL, shape=None):
    ctx = H.make_context(dim, kernel)
    shape = H.SHAPE[dim] if shape is None else shape
    x, idx = H.block(shape)
    nb = H.neighbours(x, H.max_radius(ctx))
    return ctx, shape, x, idx, nb


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", DIMS)
def test_number_density_interior_and_top_layer(dim, kernel):
    ctx, shape, x, idx, nb = _setup(dim, kernel)
    n = np.zeros(x.shape[0])
    compute_number_density(x, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_n, n)
    inside = H.layers_inside(idx, shape)
    interior = inside >= H.layers_for(H.RE_N)
    assert interior.sum() > 10
    assert np.abs(n[interior] / ctx.n0 - 1).max() < 1e-12
    # top layer away from the sides: exactly n0 minus the stencil points above it
    lateral = np.minimum(idx[:, :-1], np.asarray(shape[:-1]) - 1 - idx[:, :-1]).min(axis=1)
    top = (H.depth_below_top(idx, shape) == 0) & (lateral >= H.layers_for(H.RE_N))
    above = H.lattice_offsets(dim, H.RE_N, upper_only=True)
    missing = sum(ctx.kernel(float(np.linalg.norm(k)) * H.L0, ctx.re_n) for k in above)
    assert top.sum() > 3
    assert np.abs(n[top] - (ctx.n0 - missing)).max() < 1e-12 * ctx.n0
    # a flat free surface lies below 0.8 n0, the lower edge of the band of eq. (16)
    # (0.67-0.74 n0 for the built-in kernels)
    assert n[top].max() < 0.8 * ctx.n0


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", DIMS)
def test_viscosity_laplacian_of_r_squared(dim, kernel):
    ctx, shape, x, idx, nb = _setup(dim, kernel)
    ptype = np.zeros(x.shape[0], np.int8)
    r2 = (x**2).sum(axis=1)
    u = np.ascontiguousarray(np.repeat(r2[:, None], dim, axis=1))
    out = np.zeros_like(x)
    coef = 2 * dim / (ctx.n0_lap * ctx.lam)
    compute_laplacian_vector(x, u, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_lap, coef, out)
    interior = H.layers_inside(idx, shape) >= H.layers_for(H.RE_LAP[dim])
    assert interior.sum() > 10
    assert np.abs(out[interior] / (2 * dim) - 1).max() < 1e-9
    # a linear field has zero Laplacian in the interior, a constant one everywhere
    lin = np.ascontiguousarray(x @ np.arange(1.0, dim + 1)[:, None] * np.ones((1, dim)) + 3.0)
    compute_laplacian_vector(x, lin, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_lap, coef, out)
    assert np.abs(out[interior]).max() < 1e-9 * (2 * dim)
    const = np.full_like(x, 7.0)
    compute_laplacian_vector(x, const, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_lap, coef, out)
    assert np.abs(out).max() == 0.0


def test_viscosity_laplacian_non_fluid_rows_are_zero():
    ctx, shape, x, idx, nb = _setup(2, shape=(10, 10))
    ptype = np.zeros(x.shape[0], np.int8)
    ptype[idx[:, 1] < 2] = WALL
    u = np.ascontiguousarray(np.repeat((x**2).sum(axis=1)[:, None], 2, axis=1))
    out = np.full_like(x, np.nan)
    compute_laplacian_vector(x, u, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_lap, 1.0, out)
    assert np.all(out[ptype == WALL] == 0.0)
    assert np.all(out[ptype == FLUID] != 0.0)


def _assemble(ctx, x, nb, ptype, surface, v=None, normal=None, source=None, diag_extra=0.0, dt=H.DT):
    n = x.shape[0]
    dim = x.shape[1]
    v = np.zeros_like(x) if v is None else v
    normal = np.zeros_like(x) if normal is None else normal
    source = np.zeros(n) if source is None else source
    row_of = np.empty(n, np.int64)
    rows, particle_of_row = number_unknowns(ptype, surface, row_of)
    coef = 2 * dim / (ctx.n0_lap * ctx.lam)
    indptr, indices, data, rhs = H.call_assemble_ppe(x, v, ptype, normal, row_of, particle_of_row, nb, ctx.kernel, ctx.re_lap,
                                                     coef, diag_extra, source, ctx.rho, ctx.gravity, dt, ctx.n0_lap)
    A = sp.csr_matrix((data, indices, indptr), shape=(rows, rows))
    return A, rhs, row_of, particle_of_row, coef


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", DIMS)
def test_ppe_rows_apply_laplacian_of_r_squared(dim, kernel):
    """No surface, no walls, diag_extra 0, zero source: (M phi)_i = -c sum (phi_j - phi_i) W
    = -2D for phi = |x|^2 on interior rows."""
    ctx, shape, x, idx, nb = _setup(dim, kernel)
    ptype = np.zeros(x.shape[0], np.int8)
    surface = np.zeros(x.shape[0], bool)
    A, rhs, row_of, por, _ = _assemble(ctx, x, nb, ptype, surface)
    assert A.shape == (x.shape[0], x.shape[0])
    assert np.all(rhs == 0.0)
    phi = (x[por] ** 2).sum(axis=1)
    lap = A @ phi
    interior = H.layers_inside(idx[por], shape) >= H.layers_for(H.RE_LAP[dim])
    assert interior.sum() > 10
    assert np.abs(lap[interior] / (-2 * dim) - 1).max() < 1e-9
    # row sums: zero without the compressibility term (constants are in the kernel), except
    # where the floor of the fluid part of the diagonal at n0/4 lifts it (ppe.py docstring)
    s_lap = np.zeros(x.shape[0])
    compute_number_density(x, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_lap, s_lap)
    c = 2 * dim / (ctx.n0_lap * ctx.lam)
    floor = 0.25 * ctx.n0_lap if H.ppe_takes_n0() else 0.0
    expected = c * np.maximum(floor - s_lap[por], 0.0)
    assert np.abs(A @ np.ones(A.shape[0]) - expected).max() < 1e-9 * A.diagonal().max()
    assert abs(A - A.T).max() == 0.0


def test_ppe_matrix_equals_dense_assembly_with_surface_walls_and_source():
    """Independent dense assembly of the ppe.py docstring formula on a 2D block with a
    top surface layer, two wall layers below (normal +z), a random source and diag_extra."""
    ctx = H.make_context(2)
    xf, idf = H.block((12, 10), origin=(0.0, 0.0))
    # one fluid particle alone on the wall, 5 l0 from the block: no fluid neighbour, so its
    # row has only the floor of the diagonal (where ppe.py has one)
    xf = np.vstack([xf, [[16.5 * H.L0, 0.5 * H.L0]]])
    idf = np.vstack([idf, [[16, 0]]])
    xw, _ = H.block((20, 2), origin=(0.0, -2 * H.L0))
    x = np.ascontiguousarray(np.vstack([xf, xw]))
    n = x.shape[0]
    ptype = np.r_[np.zeros(len(xf), np.int8), np.full(len(xw), WALL, np.int8)]
    normal = np.zeros_like(x)
    normal[ptype == WALL, 1] = 1.0
    rng = np.random.default_rng(7)
    v = np.zeros_like(x)
    v[ptype == FLUID] = rng.normal(0, 0.05, (len(xf), 2))
    source = rng.normal(0, 1e4, n)
    surface = np.zeros(n, bool)
    surface[: len(xf)] = idf[:, 1] == 9
    q = 0.25
    nb = H.neighbours(x, H.max_radius(ctx))
    A, rhs, row_of, por, c = _assemble(ctx, x, nb, ptype, surface, v=v, normal=normal, source=source, diag_extra=q)

    unknown = (ptype == FLUID) & ~surface
    assert np.array_equal(np.flatnonzero(unknown), np.sort(por))
    assert np.array_equal(row_of[por], np.arange(len(por)))
    assert np.all(row_of[~unknown] == -1)
    d = cdist(x, x)
    re = ctx.re_lap
    W = np.where((d < re) & (d > 0), re / (0.85 * d + 0.15 * re) - 1.0, 0.0)
    W[d >= re] = 0.0
    ii = por
    dense = -c * W[np.ix_(ii, ii)]
    fluid_sum = W[np.ix_(ii, np.flatnonzero(ptype == FLUID))].sum(axis=1)
    if H.ppe_takes_n0():  # floor of the fluid part of the diagonal at n0/4 (ppe.py docstring)
        fluid_sum = np.maximum(fluid_sum, 0.25 * ctx.n0_lap)
    np.fill_diagonal(dense, c * fluid_sum + q)
    g = ctx.gravity
    b = -source[ii].copy()
    for r, i in enumerate(ii):
        for j in np.flatnonzero((ptype == WALL) & (W[i] > 0)):
            rij = x[j] - x[i]
            nj = normal[j]
            off = ctx.rho * (g @ rij - (g @ nj) * (rij @ nj)) + ctx.rho / H.DT * min(v[i] @ nj, 0.0) * (rij @ nj)
            b[r] += c * W[i, j] * off
    lonely = row_of[len(xf) - 1]
    assert lonely >= 0 and A[lonely].nnz == 1
    assert np.abs(A.toarray() - dense).max() <= 1e-12 * np.abs(dense).max()
    assert np.abs(rhs - b).max() <= 1e-10 * np.abs(b).max()


def test_wall_offset_hydrostatic_at_rest():
    """boundary.py: for fluid at rest on a wall (V* = g dt) b_ij = rho g.r_ij, for a floor
    and for a side wall; fluid leaving the wall gets only the tangential hydrostatic part."""
    g = np.array([0.0, -9.8])
    rho, dt = 1000.0, 0.002
    x = np.array([[0.0, 0.0], [0.01, -0.02], [-0.02, 0.01]])
    normal = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    v = np.zeros_like(x)
    v[0] = g * dt
    for j in (1, 2):
        assert wall_pressure_offset(x, v, normal, 0, j, rho, g, dt) == pytest.approx(rho * g @ (x[j] - x[0]), rel=1e-12)
    v[0] = [0.0, 0.3]  # moving up, away from the floor: only rho (g.r - (g.n)(r.n)) = 0 for a floor
    assert wall_pressure_offset(x, v, normal, 0, 1, rho, g, dt) == pytest.approx(0.0, abs=1e-12)


def test_scatter_pressure_clamps_and_zeroes_non_rows():
    row_of = np.array([0, -1, 1, 2, -1], np.int64)
    sol = np.array([5.0, -3.0, 2.0])
    p = np.full(5, 99.0)
    scatter_pressure(sol, row_of, True, p)
    assert p.tolist() == [5.0, 0.0, 0.0, 2.0, 0.0]
    scatter_pressure(sol, row_of, False, p)
    assert p.tolist() == [5.0, 0.0, -3.0, 2.0, 0.0]


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", DIMS)
def test_divergence_of_linear_field_is_trace(dim, kernel):
    ctx, shape, x, idx, nb = _setup(dim, kernel)
    rng = np.random.default_rng(dim)
    A = rng.normal(0, 1.0, (dim, dim))  # not symmetric
    u = np.ascontiguousarray(x @ A.T + rng.normal(0, 1, dim))  # u_i = A x_i + const
    ptype = np.zeros(x.shape[0], np.int8)
    div = np.zeros(x.shape[0])
    compute_divergence(x, u, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_grad, dim / ctx.n0_grad, div)
    interior = H.layers_inside(idx, shape) >= H.layers_for(H.RE_GRAD)
    assert np.abs(div[interior] - np.trace(A)).max() < 1e-9 * np.abs(A).max()
    # a rotation / pure shear has zero divergence
    S = A - np.diag(np.diag(A))
    u = np.ascontiguousarray(x @ S.T)
    compute_divergence(x, u, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_grad, dim / ctx.n0_grad, div)
    assert np.abs(div[interior]).max() < 1e-9 * np.abs(A).max()
    # non-fluid rows are 0
    ptype[:5] = WALL
    compute_divergence(x, u, ptype, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_grad, dim / ctx.n0_grad, div)
    assert np.all(div[:5] == 0.0)

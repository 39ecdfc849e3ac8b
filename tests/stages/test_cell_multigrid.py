"""The cell-aggregation multigrid behind ``pbicgstab_multigrid``: aggregates of a lattice,
the Galerkin coarse matrix, a V-cycle that is a fixed linear operator, iteration counts
that hardly grow with resolution, and a simulation that gives the same pressures as the
Jacobi-preconditioned solver."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import lattice_helpers as H
from mpsframe.stages.registry import REGISTRIES
from mpsframe.stages.solver.cell_multigrid import build_hierarchy, cell_aggregates, galerkin_coarse, v_cycle_of
from physics._sim import simulation
from stages.test_stage_solvers import grid_positions, poisson


@pytest.mark.parametrize("shape, size", [((8, 6), 4), ((4, 6, 2), 8)])
def test_a_cell_of_two_spacings_holds_four_lattice_points_in_2d_and_eight_in_3d(shape, size):
    x, _ = H.block(shape)
    agg, m, mstart, members = cell_aggregates(x, 2 * H.L0)
    assert m == x.shape[0] // size
    assert np.all(np.diff(mstart) == size)
    assert sorted(members) == list(range(x.shape[0]))  # every point in exactly one aggregate
    for I in range(m):
        group = members[mstart[I]:mstart[I + 1]]
        assert np.all(agg[group] == I)
        assert np.ptp(x[group], axis=0).max() == pytest.approx(H.L0)  # neighbours, one spacing apart


def test_galerkin_coarse_matrix_is_t_transpose_a_t():
    rng = np.random.default_rng(3)
    A = sp.random(60, 60, density=0.15, random_state=rng, format="csr") + sp.identity(60, format="csr")
    agg = rng.permutation(np.arange(60) % 7)
    order = np.argsort(agg, kind="stable")
    mstart = np.searchsorted(agg[order], np.arange(8))
    A = A.tocsr()
    c_indptr, c_indices, c_data = galerkin_coarse(A.indptr.astype(np.int64), A.indices.astype(np.int64), A.data,
                                                  agg.astype(np.int64), 7, mstart.astype(np.int64), order.astype(np.int64))
    coarse = sp.csr_matrix((c_data, c_indices, c_indptr), shape=(7, 7)).toarray()
    T = sp.csr_matrix((np.ones(60), (np.arange(60), agg)), shape=(60, 7))
    np.testing.assert_allclose(coarse, (T.T @ A @ T).toarray(), rtol=1e-12, atol=1e-12)


def test_a_matrix_small_enough_is_inverted_whole_with_its_duplicate_entries_summed():
    """CSR may hold a column twice in a row (scipy sums such entries); the dense
    coarsest level must sum them too, or the V-cycle inverts a different matrix."""
    indptr = np.array([0, 3, 5, 7], dtype=np.int64)
    indices = np.array([0, 0, 1, 0, 1, 1, 2], dtype=np.int64)  # (0, 0) twice
    data = np.array([2.0, 1.5, -1.0, -1.0, 3.0, -0.5, 2.5])
    A = sp.csr_matrix((data, indices, indptr), shape=(3, 3))
    h = build_hierarchy(indptr, indices, data, np.zeros((3, 2)), 1.0, 200)
    assert h.row_off.tolist() == [0, 3]  # no coarse level: the matrix itself is inverted
    np.testing.assert_allclose(h.coarse_inv @ A.toarray(), np.eye(3), atol=1e-12)


def _apply(A, h, r, **kw):
    work = h.row_off[-1]
    z = np.empty_like(r)
    v_cycle_of(A.indptr, A.indices, A.data, h, r, z, np.empty(work), np.empty(work), np.empty(work),
               kw.get("omega", 0.8), kw.get("sweeps", 2), kw.get("scale", 1.5))
    return z


def test_the_v_cycle_is_a_fixed_linear_operator_down_to_a_small_dense_level():
    """A Krylov method needs M^-1 linear and the same at every call."""
    A = poisson(40, 0.0)
    h = build_hierarchy(A.indptr, A.indices, A.data, grid_positions(40), 2 * H.L0, 50)
    rows = np.diff(h.row_off)
    assert rows[0] == 1600 and np.all(np.diff(rows) < 0) and rows[-1] <= 50 and len(rows) >= 4
    rng = np.random.default_rng(1)
    r1, r2 = rng.standard_normal(1600), rng.standard_normal(1600)
    combined = _apply(A, h, 2.5 * r1 + r2)
    np.testing.assert_allclose(combined, 2.5 * _apply(A, h, r1) + _apply(A, h, r2), rtol=0, atol=1e-10 * np.abs(combined).max())
    np.testing.assert_array_equal(_apply(A, h, r1), _apply(A, h, r1))


def _iterations(name, n):
    A = poisson(n, 0.0)
    b = np.random.default_rng(n).standard_normal(A.shape[0])
    cls = REGISTRIES["solver"].get(name)
    solve = cls(cls.Params(rtol=1e-8)).build(H.bare_context(2))
    res = solve(A, b, np.zeros_like(b), grid_positions(n)) if cls.uses_positions else solve(A, b, np.zeros_like(b))
    assert res.converged
    return res.iterations


def test_multigrid_iterations_grow_far_slower_with_resolution():
    """The property that pays for the V-cycle: from a 32 x 32 to a 128 x 128 Poisson grid
    Jacobi-BiCGSTAB's iterations grow about with the grid size (81 -> 283 when written),
    the multigrid's about half as fast (5 -> 10), and at 128 x 128 it needs a tenth."""
    mg = {n: _iterations("pbicgstab_multigrid", n) for n in (32, 128)}
    jacobi = {n: _iterations("pbicgstab", n) for n in (32, 128)}
    assert jacobi[128] >= 3 * jacobi[32]
    assert mg[128] / mg[32] <= 0.65 * jacobi[128] / jacobi[32]
    assert mg[128] * 10 <= jacobi[128]


def test_a_dam_break_gives_the_pressures_of_the_jacobi_solver():
    """The pipeline hands the unknowns' positions to the stage: 40 steps of the column
    collapse at a/20 with both solvers at rtol 1e-10 end with the same particles and
    pressures (the two differ by round-off, which the flow amplifies a little)."""
    runs = {}
    for solver in ("pbicgstab", "pbicgstab_multigrid"):
        sim = simulation("collapse2d.yaml", f"numerics.stages.solver={{type: {solver}, rtol: 1.0e-10}}")
        for _ in range(40):
            sim.step(sim.choose_dt())
        runs[solver] = (sim.state["x"].copy(), sim.state["p"].copy(), sim.solver_stats.iterations_total)
    (x_j, p_j, it_j), (x_m, p_m, it_m) = runs["pbicgstab"], runs["pbicgstab_multigrid"]
    rho_g_h = 1000.0 * 9.81 * 0.2
    assert np.abs(x_m - x_j).max() <= 1e-6  # m, against l0 = 5 mm
    assert np.abs(p_m - p_j).max() <= 1e-4 * rho_g_h
    assert it_m * 3 <= it_j


def test_two_multigrid_runs_are_bit_identical():
    """The aggregation sorts stably and no V-cycle loop reduces across threads, so a run
    repeats to the bit (as tests/assembly/test_reproducible.py asks of pbicgstab)."""
    ends = []
    for _ in range(2):
        sim = simulation("collapse2d.yaml", "numerics.stages.solver.type=pbicgstab_multigrid")
        for _ in range(20):
            sim.step(sim.choose_dt())
        ends.append((sim.state["x"].copy(), sim.state["p"].copy()))
    np.testing.assert_array_equal(ends[0][0], ends[1][0])
    np.testing.assert_array_equal(ends[0][1], ends[1][1])

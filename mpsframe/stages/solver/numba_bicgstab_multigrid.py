"""BiCGSTAB preconditioned by a cell-aggregation multigrid V-cycle, compiled with numba.

It solves the pressure Poisson equation (SPEC eqs. (6) and (13), the Laplacian of the
pressure against the mixed source, P = 0 on the free surface) like ``pbicgstab``.
The Jacobi-preconditioned ``pbicgstab`` needs 150-230 iterations on the PPE at the
paper's l0 = 0.02 m, where the solve is two thirds of a step; one V-cycle of
:mod:`cell_multigrid` per half-step brings that to about 10, at the cost of about six
sparse products per V-cycle.  The hierarchy is built from the unknowns' positions for
every step's matrix (the stage declares ``uses_positions``).  Right preconditioning,
converged on the true residual |b - A x| / |b| as ``pbicgstab``.
Usage: ``solver: {type: pbicgstab_multigrid, rtol: 1.0e-8}``.
"""
from __future__ import annotations

import numpy as np
from numba import njit
from pydantic import Field

from mpsframe.stages.base import BuildContext, SolveResult, Stage, vector_bytes
from mpsframe.stages.registry import register
from mpsframe.stages.solver.cell_multigrid import build_hierarchy, hierarchy_bytes_estimate
from mpsframe.stages.solver.numba_bicgstab import BICGSTAB_VECTORS, right_preconditioned_bicgstab
from mpsframe.stages.solver.numba_kernels import NumbaKrylovParams, judged_result, solve_threads


class MultigridParams(NumbaKrylovParams):
    maxiter: int = Field(500, gt=0, description="iteration cap")
    cell: float = Field(2.0, gt=1.0, description="edge of the finest aggregation cell (l0); each coarser level doubles it")
    sweeps: int = Field(1, ge=1, le=8, description="weighted-Jacobi sweeps before and after each coarse correction")
    omega: float = Field(0.8, gt=0.0, le=1.0, description="weight of the Jacobi sweeps (1)")
    scale: float = Field(1.5, gt=0.0, le=3.0, description="over-correction factor of the coarse levels (1)")
    max_coarse: int = Field(200, ge=1, le=5000, description="rows of the coarsest level, inverted densely")


@njit(cache=True)
def bicgstab_multigrid(indptr, indices, data, b, x0, rtol, maxiter, h, omega, sweeps, scale):
    """Solve A x = b (CSR) with one V-cycle of the hierarchy ``h`` (:class:`Hierarchy`)
    as right preconditioner; returns (x, iterations, converged)."""
    return right_preconditioned_bicgstab(indptr, indices, data, b, x0, rtol, maxiter, h.inv_diag, h, omega, sweeps, scale,
                                         data)


@register
class NumbaBiCGSTABMultigrid(Stage):
    kind = "solver"
    name = "pbicgstab_multigrid"
    Params = MultigridParams
    uses_positions = True

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        p = self.params
        return (vector_bytes(BICGSTAB_VECTORS, rows)
                + hierarchy_bytes_estimate(ctx.dim, rows, p.cell, ctx.re_lap / ctx.l0, p.max_coarse))

    def build(self, ctx: BuildContext):
        p = self.params
        cell_m = p.cell * ctx.l0

        def solve(A, b, x0, positions):
            if b.size == 0:
                return SolveResult(b.copy(), 0, 0.0, True)
            A = A.tocsr()
            with solve_threads(A.nnz, p.parallel_nonzeros) as threads:
                h = build_hierarchy(A.indptr, A.indices, A.data, positions, cell_m, p.max_coarse)
                x, iterations, converged = bicgstab_multigrid(
                    A.indptr, A.indices, A.data, np.ascontiguousarray(b, dtype=np.float64),
                    np.ascontiguousarray(x0, dtype=np.float64), p.rtol, p.maxiter, h, p.omega, p.sweeps, p.scale,
                )
            return judged_result(A, x, b, iterations, converged, p.rtol, threads)

        return solve

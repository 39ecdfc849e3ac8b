"""Smoothed-aggregation algebraic multigrid (pyamg) as a CG preconditioner.

The hierarchy is set up for each step's matrix; one V-cycle preconditions each CG
iteration, which keeps the iteration count nearly independent of resolution.
Usage: ``solver: {type: amg, rtol: 1.0e-8, maxiter: 500}``.
"""
from __future__ import annotations

import numpy as np
import pyamg
from pydantic import Field

from mpsframe.stages.base import BuildContext, SolveResult, Stage, StageParams, vector_bytes
from mpsframe.stages.registry import register
from mpsframe.stages.solver.scipy_krylov import relative_residual


AMG_HIERARCHY_FRACTION = 0.6  # bytes of the pyamg hierarchy per byte of the fine matrix (an upper estimate)


class AMGParams(StageParams):
    rtol: float = Field(1e-8, gt=0, lt=1, description="relative residual |b - A x| / |b| to reach (1)")
    maxiter: int = Field(500, gt=0, description="iteration cap of the outer CG")
    max_coarse: int = Field(500, gt=1, description="size of the coarsest level, solved directly")


@register
class AMG(Stage):
    kind = "solver"
    name = "amg"
    Params = AMGParams
    requires_symmetric = True

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        # pyamg's coarse matrices with their P and R: 0.38-0.59 of the PPE matrix's bytes
        # on tank2d and bend90 at l0 = 0.08 m (operator complexity 1.04-1.08); CG's vectors
        return int(AMG_HIERARCHY_FRACTION * nnz * (8 + 4)) + vector_bytes(8, rows)  # float64 + int32 per entry

    def build(self, ctx: BuildContext):
        p = self.params

        def solve(A, b, x0):
            if b.size == 0:
                return SolveResult(b.copy(), 0, 0.0, True)
            A = A.tocsr()
            A.sort_indices()
            ml = pyamg.smoothed_aggregation_solver(A, symmetry="symmetric", max_coarse=p.max_coarse)
            residuals: list[float] = []
            x = ml.solve(b, x0=x0, tol=p.rtol, accel="cg", maxiter=p.maxiter, residuals=residuals)
            iterations = max(len(residuals) - 1, 0)
            res = relative_residual(A, x, b)
            nb = float(np.linalg.norm(b))
            converged = bool(residuals) and residuals[-1] <= p.rtol * (nb if nb > 0 else 1.0)
            return SolveResult(np.asarray(x).ravel(), iterations, res, converged)

        return solve

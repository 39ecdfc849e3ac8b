"""Krylov solvers of scipy for the PPE: conjugate gradients, BiCGSTAB and GMRES.

CG suits the symmetric positive definite PPE matrix; BiCGSTAB and restarted GMRES
also handle non-symmetric ones (``numerics.laplacian: corrected``; where its
correction makes some diagonal entries negative, in 3D, GMRES converged where BiCGSTAB
stalled).  The optional Jacobi preconditioner
divides by the diagonal.  A solve that does not reach ``rtol`` within ``maxiter`` is
reported as not converged (the run then stops), never silently accepted.
Usage: ``solver: {type: cg, rtol: 1.0e-8, maxiter: 2000, preconditioner: jacobi}``.
"""
from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from pydantic import Field

from mpsframe.stages.base import BuildContext, SolveResult, Stage, StageParams, vector_bytes
from mpsframe.stages.registry import register


class KrylovParams(StageParams):
    rtol: float = Field(1e-8, gt=0, lt=1, description="relative residual |b - A x| / |b| to reach (1)")
    maxiter: int = Field(2000, gt=0, description="iteration cap")
    preconditioner: Literal["none", "jacobi"] = Field("jacobi", description="left preconditioner")


def relative_residual(A, x, b) -> float:
    nb = float(np.linalg.norm(b))
    r = float(np.linalg.norm(b - A @ x))
    return r / nb if nb > 0 else r


class GMRESParams(KrylovParams):
    restart: int = Field(100, gt=1, description="Krylov subspace size before a restart")


def _krylov_solve(method, params: KrylovParams, A: sp.csr_matrix, b: np.ndarray, x0: np.ndarray,
                  maxiter: int | None = None, **extra) -> SolveResult:
    if b.size == 0:
        return SolveResult(b.copy(), 0, 0.0, True)
    M = None
    if params.preconditioner == "jacobi":
        inv_diag = 1.0 / A.diagonal()
        M = spla.LinearOperator(A.shape, matvec=lambda r: inv_diag * r, dtype=np.float64)
    count = [0]

    def tick(_):
        count[0] += 1

    maxiter = params.maxiter if maxiter is None else maxiter
    x, info = method(A, b, x0=x0, rtol=params.rtol, atol=0.0, maxiter=maxiter, M=M, callback=tick, **extra)
    return SolveResult(x, count[0], relative_residual(A, x, b), info == 0)


@register
class ConjugateGradient(Stage):
    kind = "solver"
    name = "cg"
    Params = KrylovParams
    requires_symmetric = True

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        return vector_bytes(8, rows)  # scipy's x, r, p, q, z, D^-1, b - A x (and x0's copy)

    def build(self, ctx: BuildContext):
        return lambda A, b, x0: _krylov_solve(spla.cg, self.params, A, b, x0)


@register
class BiCGSTAB(Stage):
    kind = "solver"
    name = "bicgstab"
    Params = KrylovParams

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        return vector_bytes(12, rows)  # scipy's nine iteration vectors, D^-1, x0's copy, b - A x

    def build(self, ctx: BuildContext):
        return lambda A, b, x0: _krylov_solve(spla.bicgstab, self.params, A, b, x0)


@register
class GMRES(Stage):
    kind = "solver"
    name = "gmres"
    Params = GMRESParams

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        restart = min(self.params.restart, self.params.maxiter)
        # the Krylov basis of restart + 1 vectors dominates: at 400k unknowns and the default
        # restart of 100 it is 0.3 GiB; plus the Hessenberg matrix and a few vectors
        return vector_bytes(restart + 6, rows) + 8 * (restart + 1) * (restart + 2)

    def build(self, ctx: BuildContext):
        p = self.params
        # maxiter caps the inner iterations, as for the other solvers (scipy's counts restarts)
        restart = min(p.restart, p.maxiter)
        outer = -(-p.maxiter // restart)
        return lambda A, b, x0: _krylov_solve(spla.gmres, p, A, b, x0, maxiter=outer, restart=restart, callback_type="pr_norm")

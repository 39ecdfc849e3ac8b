"""Jacobi-preconditioned conjugate gradients compiled with numba, on every core (a small system on one).

The same iteration as ``cg`` with ``preconditioner: jacobi`` (scipy), but the sparse
matrix-vector product and the vector updates run in parallel loops without Python
in between, which on the 3D PPE (about 40 entries per row) roughly halves the solve
time on two cores.  For the symmetric PPE of the plain Laplacian only.
Usage: ``solver: {type: pcg, rtol: 1.0e-8, maxiter: 2000}``.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from mpsframe.stages.base import BuildContext, Stage, vector_bytes
from mpsframe.stages.registry import register
from mpsframe.stages.solver.numba_kernels import NumbaKrylovParams, krylov_solve_function, dot, matvec, matvec_dot


@njit(cache=True, parallel=True)
def _residual_and_precondition(b, ax, inv_diag, r, z):
    """r = b - A x, z = D^-1 r; returns r . z."""
    rz = 0.0
    for i in prange(b.shape[0]):
        r[i] = b[i] - ax[i]
        z[i] = inv_diag[i] * r[i]
        rz += r[i] * z[i]
    return rz


@njit(cache=True, parallel=True)
def _step(x, r, p, q, alpha, inv_diag, z):
    """x += alpha p, r -= alpha q, z = D^-1 r; returns (r . z, r . r)."""
    rz = 0.0
    rr = 0.0
    for i in prange(x.shape[0]):
        x[i] += alpha * p[i]
        r[i] -= alpha * q[i]
        z[i] = inv_diag[i] * r[i]
        rz += r[i] * z[i]
        rr += r[i] * r[i]
    return rz, rr


@njit(cache=True, parallel=True)
def _new_direction(p, z, beta):
    for i in prange(p.shape[0]):
        p[i] = z[i] + beta * p[i]


@njit(cache=True)
def pcg_jacobi(indptr, indices, data, diag, b, x0, rtol, maxiter):
    """Solve A x = b (A symmetric positive definite, CSR); returns (x, iterations, converged)."""
    n = b.shape[0]
    bnorm = np.sqrt(dot(b, b))
    if bnorm == 0.0:  # the solution is x = 0 (as scipy returns)
        return np.zeros(n), 0, True
    x = x0.copy()
    inv_diag = 1.0 / diag
    r = np.empty(n)
    z = np.empty(n)
    q = np.empty(n)
    matvec(indptr, indices, data, x, q)
    rz = _residual_and_precondition(b, q, inv_diag, r, z)
    target = rtol * bnorm
    if np.sqrt(dot(r, r)) <= target:
        return x, 0, True
    p = z.copy()
    for it in range(1, maxiter + 1):
        pq = matvec_dot(indptr, indices, data, p, q, p)
        if pq <= 0.0:  # not positive definite along p: stop, reported as not converged
            return x, it, False
        alpha = rz / pq
        rz_new, rr = _step(x, r, p, q, alpha, inv_diag, z)
        if np.sqrt(rr) <= target:
            return x, it, True
        _new_direction(p, z, rz_new / rz)
        rz = rz_new
    return x, maxiter, False


@register
class NumbaPCG(Stage):
    kind = "solver"
    name = "pcg"
    Params = NumbaKrylovParams
    requires_symmetric = True

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        return vector_bytes(8, rows)  # x, r, z, p, q, the diagonal and its inverse, b - A x

    def build(self, ctx: BuildContext):
        return krylov_solve_function(pcg_jacobi, self.params)

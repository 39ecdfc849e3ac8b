"""Jacobi-preconditioned BiCGSTAB compiled with numba, on every core (a small system on one).

The same iteration as scipy's ``bicgstab`` with ``preconditioner: jacobi`` (right
preconditioning, converged on the true residual |b - A x| / |b|), for the
non-symmetric PPE of ``numerics.laplacian: corrected``.  scipy runs each of the two
sparse products per iteration on one core with Python between the vector updates;
here the products and the fused updates run in parallel loops.  The iteration,
``right_preconditioned_bicgstab``, is the one ``pbicgstab_multigrid`` runs with a
V-cycle in place of D^-1.
Usage: ``solver: {type: pbicgstab, rtol: 1.0e-8, maxiter: 2000}``.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from mpsframe.stages.base import BuildContext, Stage, vector_bytes
from mpsframe.stages.registry import register
from mpsframe.stages.solver.cell_multigrid import v_cycle_of
from mpsframe.stages.solver.numba_kernels import (NumbaKrylovParams, dot, krylov_solve_function, matvec, matvec_dot,
                                                  matvec_dots)


# float64 vectors of one solve: x, r, r_shadow, p, v, phat, s, shat, t, D^-1 (and the
# diagonal), and b - A x of the judged result
BICGSTAB_VECTORS = 12


@njit(cache=True, parallel=True)
def _new_direction(p, r, v, beta, omega, jacobi, inv_diag, phat):
    """p = r + beta (p - omega v); with ``jacobi`` also phat = D^-1 p (fused: one pass)."""
    for i in prange(p.shape[0]):
        p[i] = r[i] + beta * (p[i] - omega * v[i])
        if jacobi:
            phat[i] = inv_diag[i] * p[i]


@njit(cache=True, parallel=True)
def _half_step(r, v, alpha, s, jacobi, inv_diag, shat):
    """s = r - alpha v, with ``jacobi`` also shat = D^-1 s; returns s . s."""
    ss = 0.0
    for i in prange(r.shape[0]):
        s[i] = r[i] - alpha * v[i]
        if jacobi:
            shat[i] = inv_diag[i] * s[i]
        ss += s[i] * s[i]
    return ss


@njit(cache=True, parallel=True)
def _full_step(x, r, s, t, phat, shat, alpha, omega, r_shadow):
    """x += alpha phat + omega shat, r = s - omega t; returns (r . r, r_shadow . r)."""
    rr = 0.0
    rho = 0.0
    for i in prange(x.shape[0]):
        x[i] += alpha * phat[i] + omega * shat[i]
        r[i] = s[i] - omega * t[i]
        rr += r[i] * r[i]
        rho += r_shadow[i] * r[i]
    return rr, rho


@njit(cache=True, parallel=True)
def _add_scaled(x, alpha, y):
    for i in prange(x.shape[0]):
        x[i] += alpha * y[i]


@njit(cache=True)
def right_preconditioned_bicgstab(indptr, indices, data, b, x0, rtol, maxiter, inv_diag, hierarchy, omega, sweeps,
                                  scale, vcycle_data):
    """Solve A x = b (CSR) by BiCGSTAB with right preconditioning, converged on
    |r| <= rtol |b|; returns (x, iterations, converged).  The preconditioner is one
    V-cycle of ``hierarchy`` (a :class:`Hierarchy`; ``inv_diag`` its level-0 part) on the
    matrix values ``vcycle_data`` (``data`` itself; a benchmark passes a float32 copy), or,
    with ``hierarchy=None``, Jacobi with ``inv_diag`` fused into the vector updates.
    numba prunes the branches on ``hierarchy is None`` by its type, so the Jacobi
    version compiles no V-cycle.  A breakdown (rho or omega reaching zero before
    convergence) returns converged=False."""
    n = b.shape[0]
    bnorm = np.sqrt(dot(b, b))
    if bnorm == 0.0:  # the solution is x = 0 (as scipy returns)
        return np.zeros(n), 0, True
    target = rtol * bnorm
    x = x0.copy()
    r = np.empty(n)
    matvec(indptr, indices, data, x, r)
    for i in range(n):
        r[i] = b[i] - r[i]
    rho = dot(r, r)  # = r_shadow . r, as the shadow residual starts as r
    if np.sqrt(rho) <= target:
        return x, 0, True
    r_shadow = r.copy()
    p = np.zeros(n)
    v = np.zeros(n)
    phat = np.empty(n)
    s = np.empty(n)
    shat = np.empty(n)
    t = np.empty(n)
    jacobi = hierarchy is None
    if hierarchy is None:
        work = 0
    else:
        work = hierarchy.row_off[-1]
    xw, bw, tw = np.empty(work), np.empty(work), np.empty(work)
    rho_prev = 1.0
    alpha = 1.0
    w = 1.0
    for it in range(1, maxiter + 1):
        if rho == 0.0:
            return x, it, False
        beta = (rho / rho_prev) * (alpha / w)
        _new_direction(p, r, v, beta, w, jacobi, inv_diag, phat)
        if hierarchy is not None:
            v_cycle_of(indptr, indices, vcycle_data, hierarchy, p, phat, xw, bw, tw, omega, sweeps, scale)
        sv = matvec_dot(indptr, indices, data, phat, v, r_shadow)
        if sv == 0.0:
            return x, it, False
        alpha = rho / sv
        ss = _half_step(r, v, alpha, s, jacobi, inv_diag, shat)
        if np.sqrt(ss) <= target:
            _add_scaled(x, alpha, phat)
            return x, it, True
        if hierarchy is not None:
            v_cycle_of(indptr, indices, vcycle_data, hierarchy, s, shat, xw, bw, tw, omega, sweeps, scale)
        ts, tt = matvec_dots(indptr, indices, data, shat, t, s)
        if tt == 0.0:
            return x, it, False
        w = ts / tt
        rho_prev = rho
        rr, rho = _full_step(x, r, s, t, phat, shat, alpha, w, r_shadow)
        if np.sqrt(rr) <= target:
            return x, it, True
        if w == 0.0:
            return x, it, False
    return x, maxiter, False


@njit(cache=True)
def pbicgstab_jacobi(indptr, indices, data, diag, b, x0, rtol, maxiter):
    """Solve A x = b (A square CSR, non-zero diagonal ``diag``) by Jacobi-preconditioned
    BiCGSTAB; returns (x, iterations, converged)."""
    return right_preconditioned_bicgstab(indptr, indices, data, b, x0, rtol, maxiter, 1.0 / diag, None, 1.0, 1, 1.0,
                                         data)


@register
class NumbaBiCGSTAB(Stage):
    kind = "solver"
    name = "pbicgstab"
    Params = NumbaKrylovParams

    def workspace_bytes(self, ctx: BuildContext, rows: int, nnz: int) -> int:
        return vector_bytes(BICGSTAB_VECTORS, rows)

    def build(self, ctx: BuildContext):
        return krylov_solve_function(pbicgstab_jacobi, self.params)

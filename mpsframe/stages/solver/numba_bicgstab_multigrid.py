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
from numba import njit, prange
from pydantic import Field

from mpsframe.stages.base import BuildContext, SolveResult, Stage
from mpsframe.stages.registry import register
from mpsframe.stages.solver.cell_multigrid import build_hierarchy, v_cycle
from mpsframe.stages.solver.numba_kernels import NumbaKrylovParams, dot, matvec, matvec_dot, matvec_dots
from mpsframe.stages.solver.scipy_krylov import relative_residual


class MultigridParams(NumbaKrylovParams):
    maxiter: int = Field(500, gt=0, description="iteration cap")
    cell: float = Field(2.0, gt=1.0, description="edge of the finest aggregation cell (l0); each coarser level doubles it")
    sweeps: int = Field(1, ge=1, le=8, description="weighted-Jacobi sweeps before and after each coarse correction")
    omega: float = Field(0.8, gt=0.0, le=1.0, description="weight of the Jacobi sweeps (1)")
    scale: float = Field(1.5, gt=0.0, le=3.0, description="over-correction factor of the coarse levels (1)")
    max_coarse: int = Field(200, ge=1, le=5000, description="rows of the coarsest level, inverted densely")


@njit(cache=True, parallel=True)
def _new_direction(p, r, v, beta, omega):
    """p = r + beta (p - omega v)."""
    for i in prange(p.shape[0]):
        p[i] = r[i] + beta * (p[i] - omega * v[i])


@njit(cache=True, parallel=True)
def _half_step(r, v, alpha, s):
    """s = r - alpha v; returns s . s."""
    ss = 0.0
    for i in prange(r.shape[0]):
        s[i] = r[i] - alpha * v[i]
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
def bicgstab_multigrid(indptr, indices, data, b, x0, rtol, maxiter,
                       ip, ip_off, ix, dv, nz_off, inv_diag, agg, mstart, ms_off, members, row_off, coarse_inv,
                       omega, sweeps, scale):
    """Solve A x = b (CSR) with the V-cycle of the given hierarchy as right preconditioner;
    returns (x, iterations, converged).  A breakdown returns converged=False."""
    n = b.shape[0]
    bnorm = np.sqrt(dot(b, b))
    if bnorm == 0.0:
        return np.zeros(n), 0, True
    target = rtol * bnorm
    x = x0.copy()
    r = np.empty(n)
    matvec(indptr, indices, data, x, r)
    for i in range(n):
        r[i] = b[i] - r[i]
    rho = dot(r, r)
    if np.sqrt(rho) <= target:
        return x, 0, True
    r_shadow = r.copy()
    p = np.zeros(n)
    v = np.zeros(n)
    phat = np.empty(n)
    s = np.empty(n)
    shat = np.empty(n)
    t = np.empty(n)
    work = row_off[-1]
    xw, bw, tw = np.empty(work), np.empty(work), np.empty(work)
    rho_prev = 1.0
    alpha = 1.0
    w = 1.0
    for it in range(1, maxiter + 1):
        if rho == 0.0:
            return x, it, False
        beta = (rho / rho_prev) * (alpha / w)
        _new_direction(p, r, v, beta, w)
        v_cycle(indptr, indices, data, ip, ip_off, ix, dv, nz_off, inv_diag, agg, mstart, ms_off, members, row_off, coarse_inv,
                p, phat, xw, bw, tw, omega, sweeps, scale)
        sv = matvec_dot(indptr, indices, data, phat, v, r_shadow)
        if sv == 0.0:
            return x, it, False
        alpha = rho / sv
        ss = _half_step(r, v, alpha, s)
        if np.sqrt(ss) <= target:
            _add_scaled(x, alpha, phat)
            return x, it, True
        v_cycle(indptr, indices, data, ip, ip_off, ix, dv, nz_off, inv_diag, agg, mstart, ms_off, members, row_off, coarse_inv,
                s, shat, xw, bw, tw, omega, sweeps, scale)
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


@register
class NumbaBiCGSTABMultigrid(Stage):
    kind = "solver"
    name = "pbicgstab_multigrid"
    Params = MultigridParams
    uses_positions = True

    def build(self, ctx: BuildContext):
        p = self.params
        cell_m = p.cell * ctx.l0

        def solve(A, b, x0, positions):
            if b.size == 0:
                return SolveResult(b.copy(), 0, 0.0, True)
            A = A.tocsr()
            h = build_hierarchy(A.indptr, A.indices, A.data, positions, cell_m, p.max_coarse)
            x, iterations, converged = bicgstab_multigrid(
                A.indptr, A.indices, A.data, np.ascontiguousarray(b, dtype=np.float64),
                np.ascontiguousarray(x0, dtype=np.float64), p.rtol, p.maxiter, *h, p.omega, p.sweeps, p.scale,
            )
            residual = relative_residual(A, x, b)
            return SolveResult(x, int(iterations), residual, bool(converged) and residual <= 10 * p.rtol)

        return solve

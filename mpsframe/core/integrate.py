"""The explicit predictor and the pressure corrector — SPEC eqs. (8), (9), (11), (12)."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from mpsframe.core.fields import FLUID


@njit(cache=True, parallel=True)
def predict(x, v, ptype, accel, dt):
    """V* = V^k + dt a (8); r* = r^k + dt V* (9), for fluid particles only."""
    for i in prange(x.shape[0]):
        if ptype[i] != FLUID:
            continue
        for d in range(x.shape[1]):
            v[i, d] += dt * accel[i, d]
            x[i, d] += dt * v[i, d]


@njit(cache=True, parallel=True)
def add_gravity(accel, ptype, nu, g):
    """a = nu * lap(V) + g (the explicit forces of eq. 8); ``accel`` holds lap(V) on
    entry (or zeros when viscosity is not assembled)."""
    for i in prange(accel.shape[0]):
        if ptype[i] != FLUID:
            continue
        for d in range(accel.shape[1]):
            accel[i, d] = nu * accel[i, d] + g[d]


@njit(cache=True, parallel=True)
def correct(x, v, ptype, dv, dt):
    """V^{k+1} = V* + dv (11), r^{k+1} = r^k + dt V^{k+1} = r* + dt dv (12)."""
    for i in prange(x.shape[0]):
        if ptype[i] != FLUID:
            continue
        for d in range(x.shape[1]):
            v[i, d] += dv[i, d]
            x[i, d] += dt * dv[i, d]


@njit(cache=True, parallel=True)
def pressure_velocity_change(grad_p, ptype, rho, dt, out):
    """dv = -dt/rho grad P, the correction of eq. (11)."""
    c = -dt / rho
    for i in prange(grad_p.shape[0]):
        for d in range(grad_p.shape[1]):
            out[i, d] = c * grad_p[i, d] if ptype[i] == FLUID else 0.0


@njit(cache=True)
def count_outside(x, ptype, lo, hi):
    """Number of fluid particles outside the box [lo, hi] (m), and the first one."""
    count = 0
    first = -1
    for i in range(x.shape[0]):
        if ptype[i] != FLUID:
            continue
        for d in range(x.shape[1]):
            if not (lo[d] <= x[i, d] <= hi[d]):
                if first < 0:
                    first = i
                count += 1
                break
    return count, first


@njit(cache=True)
def all_finite(a):
    for v in a.ravel():
        if not np.isfinite(v):
            return False
    return True

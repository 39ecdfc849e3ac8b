"""Bed friction as a body force spread over the local water column (Manning's law).

The shallow-water closure of bed resistance: the bed shear stress
tau_b = rho g n^2 |u| u / h^(1/3) is carried by the whole column of depth h, so each
particle of the column decelerates by

    a = g n^2 |u| u / h^(4/3)                                    (m/s^2),

with u the particle's velocity along the plan (the axes normal to gravity, which is
along the last axis).  This stands in for the turbulent mixing that carries the bed
stress into the bulk, which the particle model does not resolve.  The local depth h
(m) is the height of the fluid column in the particle's plan cell (``cell`` wide,
edges half-way between lattice columns): top minus bottom particle plus one l0 —
exact on a resting lattice, next to a side wall too, and without the whole-layer
flicker of counting particles that cross cell edges.
Applied implicitly: u <- u / (1 + dt g n^2 |u| / h^(4/3)).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _plan_cell(x, i, lo, cell, nx, ny):
    cx = min(max(int((x[i, 0] - lo[0]) / cell), 0), nx - 1)
    cy = 0
    if ny > 1:
        cy = min(max(int((x[i, 1] - lo[1]) / cell), 0), ny - 1)
    return cx * ny + cy


@njit(cache=True)
def column_depths(x, ptype, l0, cell, out):
    """Local water depth h (m) at every fluid particle (0 elsewhere)."""
    n, dim = x.shape
    plan = dim - 1
    lo = np.full(2, np.inf)
    hi = np.full(2, -np.inf)
    for i in range(n):
        if ptype[i] != 0:
            continue
        for d in range(plan):
            lo[d] = min(lo[d], x[i, d])
            hi[d] = max(hi[d], x[i, d])
    out[:] = 0.0
    if lo[0] == np.inf:
        return
    for d in range(plan):
        lo[d] -= 0.5 * cell  # cell edges half-way between lattice columns
    nx = int((hi[0] - lo[0]) / cell) + 1
    ny = int((hi[1] - lo[1]) / cell) + 1 if plan == 2 else 1
    top = np.full(nx * ny, -np.inf)
    bottom = np.full(nx * ny, np.inf)
    up = dim - 1
    for i in range(n):
        if ptype[i] != 0:
            continue
        c = _plan_cell(x, i, lo, cell, nx, ny)
        top[c] = max(top[c], x[i, up])
        bottom[c] = min(bottom[c], x[i, up])
    for i in range(n):
        if ptype[i] != 0:
            continue
        c = _plan_cell(x, i, lo, cell, nx, ny)
        out[i] = top[c] - bottom[c] + l0


@njit(cache=True, parallel=True)
def apply_manning_friction(v, ptype, depth, manning, g, l0, dt):
    """Decelerate the plan velocity of every fluid particle (see the module docstring)."""
    dim = v.shape[1]
    k = g * manning * manning
    for i in prange(v.shape[0]):
        if ptype[i] != 0:
            continue
        u2 = 0.0
        for d in range(dim - 1):
            u2 += v[i, d] * v[i, d]
        if u2 == 0.0:
            continue
        h = max(depth[i], l0)
        factor = 1.0 / (1.0 + dt * k * math.sqrt(u2) / h ** (4.0 / 3.0))
        for d in range(dim - 1):
            v[i, d] *= factor

"""Per-particle skins of a step's neighbour list, and the check that they held.

A list built at the start of a step serves the whole step: the predicted positions,
r* after the collision, and the corrected positions.  Its pairs are widened by a skin
that covers the motion in between.  One skin for every particle, twice the fastest
particle's step, makes the list up to twice the pairs of its radius in 3D.  In a dam
break most of the water is slow while the front runs at the Courant limit (bend90 at
2 s: median speed 0.02 m/s, largest 2.5 m/s).  So each particle gets a skin sized by
the fastest fluid within reach of it: a slow particle can be struck by a fast
neighbour in the collision, and then moves about as far as the neighbour does.

The skins are a bound the flow is expected to keep, not one it must keep: the
pipeline checks before every later use that no particle has moved farther than its
skin (:func:`count_outrun`), and rebuilds the list with one common skin where one has.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from mpsframe.core.fields import FLUID
from mpsframe.core.neighbours import cell_grid


@njit(cache=True, parallel=True)
def local_skins(x, v, ptype, reach, dt, accel, factor, cap, out):
    """Fill ``out`` with each fluid particle's skin (m): ``factor * dt * (s + accel *
    dt)``, where s is the largest fluid speed (m/s) in the cells of width ``reach`` (m)
    around it (every fluid particle within ``reach``, and some farther), at most ``cap``
    (m; the pipeline's is the common skin of a pair, which the search's reach allows).
    Wall particles get 0: they do not move within a step.  Returns the mean fluid skin."""
    n = x.shape[0]
    dim = x.shape[1]
    origin, ncell = cell_grid(x, reach)
    cell_of = np.zeros(n, dtype=np.int64)
    fastest = np.zeros(ncell[0] * ncell[1] * ncell[2])  # m/s, per cell
    for i in range(n):  # serial: cells are shared between particles
        lin = 0
        for d in range(dim - 1, -1, -1):
            k = min(int((x[i, d] - origin[d]) / reach), ncell[d] - 1)
            lin = lin * ncell[d] + k
        cell_of[i] = lin
        if ptype[i] == FLUID:
            s = 0.0
            for d in range(dim):
                s += v[i, d] * v[i, d]
            s = math.sqrt(s)
            if s > fastest[lin]:
                fastest[lin] = s
    stride = np.ones(3, dtype=np.int64)
    for d in range(1, dim):
        stride[d] = stride[d - 1] * ncell[d - 1]
    total = 0.0
    fluid = 0
    for i in prange(n):
        if ptype[i] != FLUID:
            out[i] = 0.0
            continue
        lin = cell_of[i]
        k0 = lin % ncell[0]
        k1 = (lin // stride[1]) % ncell[1] if dim > 1 else 0
        k2 = lin // stride[2] if dim > 2 else 0
        s = 0.0
        for c2 in range(max(k2 - 1, 0), min(k2 + 1, ncell[2] - 1) + 1):
            for c1 in range(max(k1 - 1, 0), min(k1 + 1, ncell[1] - 1) + 1):
                for c0 in range(max(k0 - 1, 0), min(k0 + 1, ncell[0] - 1) + 1):
                    s = max(s, fastest[c2 * stride[2] + c1 * stride[1] + c0])
        out[i] = min(factor * dt * (s + accel * dt), cap)
        total += out[i]
        fluid += 1
    return total / fluid if fluid else 0.0


@njit(cache=True, parallel=True)
def count_outrun(x, x_built, skin):
    """The number of particles farther from where the list was built (``x_built``, m)
    than their skin (m): where it is 0, every pair within a radius now was within the
    radius plus the two skins then, and so is in the list."""
    n = x.shape[0]
    outrun = 0
    for i in prange(n):
        moved = 0.0
        for d in range(x.shape[1]):
            step = x[i, d] - x_built[i, d]
            moved += step * step
        if moved > skin[i] * skin[i]:
            outrun += 1
    return outrun

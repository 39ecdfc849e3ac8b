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
from mpsframe.core.neighbours import cell_grid, cell_index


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
    cell_of = np.zeros((n, 3), dtype=np.int64)
    fastest = np.zeros((ncell[2], ncell[1], ncell[0]))  # m/s, per cell
    for i in range(n):  # serial: cells are shared between particles
        for d in range(3):
            cell_of[i, d] = cell_index(x, i, d, origin, reach, ncell)
        if ptype[i] == FLUID:
            s = 0.0
            for d in range(dim):
                s += v[i, d] * v[i, d]
            s = math.sqrt(s)
            if s > fastest[cell_of[i, 2], cell_of[i, 1], cell_of[i, 0]]:
                fastest[cell_of[i, 2], cell_of[i, 1], cell_of[i, 0]] = s
    total = 0.0
    fluid = 0
    for i in prange(n):
        if ptype[i] != FLUID:
            out[i] = 0.0
            continue
        k0, k1, k2 = cell_of[i, 0], cell_of[i, 1], cell_of[i, 2]
        s = 0.0
        for c2 in range(max(k2 - 1, 0), min(k2 + 1, ncell[2] - 1) + 1):
            for c1 in range(max(k1 - 1, 0), min(k1 + 1, ncell[1] - 1) + 1):
                for c0 in range(max(k0 - 1, 0), min(k0 + 1, ncell[0] - 1) + 1):
                    s = max(s, fastest[c2, c1, c0])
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

"""Cell-linked-list neighbour search producing a CSR list of candidate pairs.

The list holds every j != i within ``radius`` of i; operators recompute the exact
distance from the current positions, so a list built with a skin stays valid for the
predicted positions of the same step.  Same code for D = 2 and 3 (a 2D grid has one
cell layer in the third direction).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _cell_coords(x, i, origin, cell, ncell):
    c = np.zeros(3, dtype=np.int64)
    for d in range(x.shape[1]):
        k = int((x[i, d] - origin[d]) / cell)
        if k < 0:
            k = 0
        if k >= ncell[d]:
            k = ncell[d] - 1
        c[d] = k
    return c


@njit(cache=True)
def bin_particles(x, origin, cell, ncell):
    """Counting sort of particles into cells; returns (cell_start, order)."""
    n = x.shape[0]
    ncells = ncell[0] * ncell[1] * ncell[2]
    cell_of = np.empty(n, dtype=np.int64)
    counts = np.zeros(ncells + 1, dtype=np.int64)
    for i in range(n):
        c = _cell_coords(x, i, origin, cell, ncell)
        lin = (c[2] * ncell[1] + c[1]) * ncell[0] + c[0]
        cell_of[i] = lin
        counts[lin + 1] += 1
    for k in range(ncells):
        counts[k + 1] += counts[k]
    fill = counts[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        lin = cell_of[i]
        order[fill[lin]] = i
        fill[lin] += 1
    return counts, order


@njit(cache=True)
def _visit(x, i, radius2, origin, cell, ncell, cell_start, order, out, write_from):
    """Count the neighbours of i (``write_from < 0``) or write them from ``write_from``."""
    c = _cell_coords(x, i, origin, cell, ncell)
    dim = x.shape[1]
    found = 0
    for cz in range(max(c[2] - 1, 0), min(c[2] + 1, ncell[2] - 1) + 1):
        for cy in range(max(c[1] - 1, 0), min(c[1] + 1, ncell[1] - 1) + 1):
            for cx in range(max(c[0] - 1, 0), min(c[0] + 1, ncell[0] - 1) + 1):
                lin = (cz * ncell[1] + cy) * ncell[0] + cx
                for k in range(cell_start[lin], cell_start[lin + 1]):
                    j = order[k]
                    if j == i:
                        continue
                    r2 = 0.0
                    for d in range(dim):
                        dx = x[j, d] - x[i, d]
                        r2 += dx * dx
                    if r2 < radius2:
                        if write_from >= 0:
                            out[write_from + found] = j
                        found += 1
    return found


@njit(cache=True, parallel=True)
def build_neighbour_list(x, radius):
    """CSR list ``(start, index)`` of all j != i with ``|x_j - x_i| < radius`` (m).

    The cell grid (cell size = radius) spans the particles' bounding box, so every
    pair within the radius lies in adjacent cells.
    """
    n = x.shape[0]
    dim = x.shape[1]
    origin = np.zeros(3)
    ncell = np.ones(3, dtype=np.int64)
    for d in range(dim):
        lo = np.inf
        hi = -np.inf
        for i in range(n):
            if x[i, d] < lo:
                lo = x[i, d]
            if x[i, d] > hi:
                hi = x[i, d]
        if n == 0:
            lo = 0.0
            hi = 0.0
        origin[d] = lo
        ncell[d] = max(1, int((hi - lo) / radius) + 1)
    cell_start, order = bin_particles(x, origin, radius, ncell)
    radius2 = radius * radius
    counts = np.zeros(n + 1, dtype=np.int64)
    no_out = np.empty(0, dtype=np.int32)
    for i in prange(n):
        counts[i + 1] = _visit(x, i, radius2, origin, radius, ncell, cell_start, order, no_out, -1)
    for i in range(n):
        counts[i + 1] += counts[i]
    index = np.empty(counts[n], dtype=np.int32)
    for i in prange(n):
        _visit(x, i, radius2, origin, radius, ncell, cell_start, order, index, counts[i])
    return counts, index

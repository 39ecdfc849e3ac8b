"""Cell-linked-list neighbour search producing a CSR list of candidate pairs.

The list holds every j != i within ``radius`` of i; operators recompute the exact
distance from the current positions, so a list built with a skin stays valid for the
predicted positions of the same step.  Same code for D = 2 and 3 (a 2D grid has one
cell layer in the third direction).

Cells are half the radius wide, so a particle scans a 5 x 5 (x 5) block of cells —
about 1.7x fewer candidate distances in 3D than 3 x 3 x 3 cells of the full radius.
Cells are numbered x-fastest, so the five cells of one (y, z) row are one contiguous
range of the cell-sorted positions; rows farther than the radius are skipped.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

CELLS_PER_RADIUS = 2


@njit(cache=True)
def _cell_index(x, i, d, origin, cell, ncell):
    """Integer cell coordinate of particle i along axis d (0 for an absent axis)."""
    if d >= x.shape[1]:
        return 0
    k = int((x[i, d] - origin[d]) / cell)
    if k < 0:
        return 0
    if k >= ncell[d]:
        return ncell[d] - 1
    return k


@njit(cache=True)
def bin_particles(x, origin, cell, ncell):
    """Counting sort of particles into cells; returns (cell_start, order)."""
    n = x.shape[0]
    ncells = ncell[0] * ncell[1] * ncell[2]
    cell_of = np.empty(n, dtype=np.int64)
    counts = np.zeros(ncells + 1, dtype=np.int64)
    for i in range(n):
        cx = _cell_index(x, i, 0, origin, cell, ncell)
        cy = _cell_index(x, i, 1, origin, cell, ncell)
        cz = _cell_index(x, i, 2, origin, cell, ncell)
        lin = (cz * ncell[1] + cy) * ncell[0] + cx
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
def _axis_gap(coord, k, origin_d, cell):
    """Distance (m) from ``coord`` to the slab of cell k along one axis (0 inside)."""
    lo = origin_d + k * cell
    if coord < lo:
        return lo - coord
    hi = lo + cell
    if coord > hi:
        return coord - hi
    return 0.0


@njit(cache=True)
def _visit(xs, order, p, radius2, origin, cell, ncell, cell_start, out, write_from):
    """Count the neighbours of sorted particle p (``write_from < 0``) or write them."""
    span = CELLS_PER_RADIUS
    px = xs[p, 0]
    py = xs[p, 1]
    pz = xs[p, 2]
    cx = min(max(int((px - origin[0]) / cell), 0), ncell[0] - 1)
    cy = min(max(int((py - origin[1]) / cell), 0), ncell[1] - 1)
    cz = min(max(int((pz - origin[2]) / cell), 0), ncell[2] - 1)
    x_lo = max(cx - span, 0)
    x_hi = min(cx + span, ncell[0] - 1)
    found = 0
    for kz in range(max(cz - span, 0), min(cz + span, ncell[2] - 1) + 1):
        gz = _axis_gap(pz, kz, origin[2], cell) if ncell[2] > 1 else 0.0
        for ky in range(max(cy - span, 0), min(cy + span, ncell[1] - 1) + 1):
            gy = _axis_gap(py, ky, origin[1], cell) if ncell[1] > 1 else 0.0
            if gy * gy + gz * gz >= radius2:
                continue
            row = (kz * ncell[1] + ky) * ncell[0]
            for q in range(cell_start[row + x_lo], cell_start[row + x_hi + 1]):
                if q == p:
                    continue
                dx = xs[q, 0] - px
                dy = xs[q, 1] - py
                dz = xs[q, 2] - pz
                if dx * dx + dy * dy + dz * dz < radius2:
                    if write_from >= 0:
                        out[write_from + found] = order[q]
                    found += 1
    return found


@njit(cache=True)
def build_neighbour_list(x, radius):
    """CSR list ``(start, index)`` of all j != i with ``|x_j - x_i| < radius`` (m)."""
    return build_neighbour_rows(x, radius, np.ones(x.shape[0], dtype=np.bool_))


@njit(cache=True, parallel=True)
def build_neighbour_rows(x, radius, wanted):
    """As :func:`build_neighbour_list`, but only the rows i with ``wanted[i]`` are filled
    (the others are empty); j runs over all particles.

    The cell grid spans the particles' bounding box, so every pair within the radius
    lies within ``CELLS_PER_RADIUS`` cells of each other along each axis.
    """
    n = x.shape[0]
    dim = x.shape[1]
    cell = radius / CELLS_PER_RADIUS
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
        ncell[d] = max(1, int((hi - lo) / cell) + 1)
    cell_start, order = bin_particles(x, origin, cell, ncell)
    xs = np.zeros((n, 3))  # positions in cell order, padded to 3 axes
    for p in prange(n):
        for d in range(dim):
            xs[p, d] = x[order[p], d]
    radius2 = radius * radius
    counts = np.zeros(n + 1, dtype=np.int64)
    no_out = np.empty(0, dtype=np.int32)
    for p in prange(n):
        if not wanted[order[p]]:
            continue
        counts[order[p] + 1] = _visit(xs, order, p, radius2, origin, cell, ncell, cell_start, no_out, -1)
    for i in range(n):
        counts[i + 1] += counts[i]
    index = np.empty(counts[n], dtype=np.int32)
    for p in prange(n):
        if not wanted[order[p]]:
            continue
        _visit(xs, order, p, radius2, origin, cell, ncell, cell_start, index, counts[order[p]])
    return counts, index


@njit(cache=True, inline="always")
def _closer(x, i, j, radius2):
    r2 = 0.0
    for d in range(x.shape[1]):
        dx = x[j, d] - x[i, d]
        r2 += dx * dx
    return r2 < radius2


@njit(cache=True, parallel=True)
def restrict_neighbour_list(x, start, index, radius):
    """The pairs of a CSR list closer than ``radius`` (m), in the same order.

    Filtering the list of the largest radius is much cheaper than a second search, and
    in 3D a list at 2.1 l0 holds a third of the pairs of one at 3.1 l0.
    """
    n = start.shape[0] - 1
    radius2 = radius * radius
    counts = np.zeros(n + 1, dtype=np.int64)
    for i in prange(n):
        c = 0
        for k in range(start[i], start[i + 1]):
            if _closer(x, i, index[k], radius2):
                c += 1
        counts[i + 1] = c
    for i in range(n):
        counts[i + 1] += counts[i]
    out = np.empty(counts[n], dtype=np.int32)
    for i in prange(n):
        c = counts[i]
        for k in range(start[i], start[i + 1]):
            if _closer(x, i, index[k], radius2):
                out[c] = index[k]
                c += 1
    return counts, out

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

from mpsframe.core.operators import distance2

CELLS_PER_RADIUS = 2
# the search's chunks of cell-sorted particles, each with its own buffer of pairs, and the
# pairs per row a chunk's buffer first has room for (it grows by half as needed)
SEARCH_CHUNKS = 256
FIRST_ROOM_PER_ROW = 32


@njit(cache=True)
def cell_index(x, i, d, origin, cell, ncell):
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
def cell_grid(x, cell):
    """``(origin, ncell)``: cells of width ``cell`` (m) over the points' bounding box, on
    3 axes (one cell along an axis the points do not have)."""
    n, dim = x.shape
    origin = np.zeros(3)
    ncell = np.ones(3, dtype=np.int64)
    for d in range(dim):
        lo = np.inf
        hi = -np.inf
        for i in range(n):
            lo = min(lo, x[i, d])
            hi = max(hi, x[i, d])
        if n == 0:
            lo = 0.0
            hi = 0.0
        origin[d] = lo
        ncell[d] = max(1, int((hi - lo) / cell) + 1)
    return origin, ncell


@njit(cache=True)
def bin_particles(x, origin, cell, ncell):
    """Counting sort of particles into cells; returns (cell_start, order)."""
    n = x.shape[0]
    ncells = ncell[0] * ncell[1] * ncell[2]
    cell_of = np.empty(n, dtype=np.int64)
    counts = np.zeros(ncells + 1, dtype=np.int64)
    for i in range(n):
        cx = cell_index(x, i, 0, origin, cell, ncell)
        cy = cell_index(x, i, 1, origin, cell, ncell)
        cz = cell_index(x, i, 2, origin, cell, ncell)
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
def _room_for(buf, need):
    """``buf``, or a copy half as long again (at least ``need`` entries) if it is shorter."""
    if need <= buf.shape[0]:
        return buf
    grown = np.empty(max(need, buf.shape[0] + buf.shape[0] // 2), dtype=np.int32)
    for k in range(buf.shape[0]):  # a loop: a slice copy compiles numba's shape checks (~3 s)
        grown[k] = buf[k]
    return grown


@njit(cache=True)
def _visit(xs, order, p, radius, near_radius, reach, reach2, origin, cell, ncell, cell_start, buf, pos, buf_near,
           pos_near):
    """Append the neighbours of sorted particle p within the radius, and within the near
    radius, each widened by the two particles' skins (``xs[:, 3]``) up to the reach, to
    ``buf`` from ``pos`` and to ``buf_near`` from ``pos_near`` (grown as needed); returns
    the buffers and their new ends."""
    span = CELLS_PER_RADIUS
    px = xs[p, 0]
    py = xs[p, 1]
    pz = xs[p, 2]
    sp = xs[p, 3]
    cx = min(max(int((px - origin[0]) / cell), 0), ncell[0] - 1)
    cy = min(max(int((py - origin[1]) / cell), 0), ncell[1] - 1)
    cz = min(max(int((pz - origin[2]) / cell), 0), ncell[2] - 1)
    x_lo = max(cx - span, 0)
    x_hi = min(cx + span, ncell[0] - 1)
    widened = radius + sp
    clamped = reach - radius - sp  # a skin of q this wide widens the pair to the reach
    near_reach = near_radius + reach - radius
    for kz in range(max(cz - span, 0), min(cz + span, ncell[2] - 1) + 1):
        gz = _axis_gap(pz, kz, origin[2], cell) if ncell[2] > 1 else 0.0
        for ky in range(max(cy - span, 0), min(cy + span, ncell[1] - 1) + 1):
            gy = _axis_gap(py, ky, origin[1], cell) if ncell[1] > 1 else 0.0
            if gy * gy + gz * gz >= reach2:
                continue
            row = (kz * ncell[1] + ky) * ncell[0]
            first = cell_start[row + x_lo]
            last = cell_start[row + x_hi + 1]
            buf = _room_for(buf, pos + last - first)
            if near_radius > 0.0:
                buf_near = _room_for(buf_near, pos_near + last - first)
            for q in range(first, last):
                dx = xs[q, 0] - px
                dy = xs[q, 1] - py
                dz = xs[q, 2] - pz
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= reach2:  # most candidates: beyond every pair's reach
                    continue
                sq = xs[q, 3]
                if sq < clamped:
                    w = widened + sq
                    if r2 >= w * w:
                        continue
                if q == p:
                    continue
                buf[pos] = order[q]
                pos += 1
                if near_radius > 0.0:
                    w = min(near_radius + sp + sq, near_reach)
                    if r2 < w * w:
                        buf_near[pos_near] = order[q]
                        pos_near += 1
    return buf, pos, buf_near, pos_near


@njit(cache=True)
def build_neighbour_list(x, radius):
    """CSR list ``(start, index)`` of all j != i with ``|x_j - x_i| < radius`` (m)."""
    return build_neighbour_rows(x, radius, np.ones(x.shape[0], dtype=np.bool_))


@njit(cache=True)
def build_neighbour_rows(x, radius, wanted):
    """As :func:`build_neighbour_list`, but only the rows i with ``wanted[i]`` are filled
    (the others are empty); j runs over all particles."""
    start, index, _, _ = build_neighbour_rows_two_radii(x, radius, 0.0, wanted)
    return start, index


@njit(cache=True)
def _rows_from_counts(counts, counts_near):
    """Turn the per-row counts of two lists (entry i + 1 for row i) into their row starts,
    in place, and return the lists' empty index arrays."""
    n = counts.shape[0] - 1
    for i in range(n):
        counts[i + 1] += counts[i]
        counts_near[i + 1] += counts_near[i]
    return np.empty(counts[n], dtype=np.int32), np.empty(counts_near[n], dtype=np.int32)


@njit(cache=True)
def build_neighbour_rows_two_radii(x, radius, near_radius, wanted):
    """The lists of :func:`build_neighbour_rows` at ``radius`` and at ``near_radius``
    (m, not larger; 0 for none) from one search: ``(start, index, near_start,
    near_index)``, each row of the near list in the order of the full one.

    In 3D the list at 2.1 l0 holds a third of the pairs of the one at 3.1 l0 that the
    Laplacian needs, and the stages that reach no farther read it instead.
    """
    return build_skinned_rows(x, radius, near_radius, wanted, np.zeros(x.shape[0]), radius)


@njit(cache=True, parallel=True)
def build_skinned_rows(x, radius, near_radius, wanted, skin, reach):
    """The two lists of :func:`build_neighbour_rows_two_radii` with every pair's radii
    widened by the skins of its two particles, up to ``reach`` (m): j is in row i where
    ``|x_j - x_i| < min(radius + skin_i + skin_j, reach)``, and in the near list where it
    is closer than ``min(near_radius + skin_i + skin_j, near_radius + reach - radius)``.

    A skin covers how far its particle may move before the list is used again, so the
    list still holds every pair within the radii then; a pair whose widening reaches the
    reach is listed as with one common skin of ``reach - radius``.  The reach sets the
    cell grid, so two calls with the same reach and positions list their common pairs in
    the same order.  The grid spans the particles' bounding box, so every pair within
    the reach lies within ``CELLS_PER_RADIUS`` cells of each other along each axis.
    """
    n = x.shape[0]
    dim = x.shape[1]
    cell = reach / CELLS_PER_RADIUS
    origin, ncell = cell_grid(x, cell)
    cell_start, order = bin_particles(x, origin, cell, ncell)
    xs = np.zeros((n, 4))  # positions in cell order, padded to 3 axes, and the skin
    for p in prange(n):
        for d in range(dim):
            xs[p, d] = x[order[p], d]
        xs[p, 3] = skin[order[p]]
    reach2 = reach * reach
    # one pass: each chunk of the cell-sorted particles appends its rows to a buffer of
    # its own, and the rows are then copied to their places (a count pass first would
    # compute every candidate distance twice: 25-35 % slower in 3D)
    chunks = min(SEARCH_CHUNKS, max(1, n // 64))
    counts = np.zeros(n + 1, dtype=np.int64)
    counts_near = np.zeros(n + 1, dtype=np.int64)
    begins = np.zeros(n, dtype=np.int64)  # where sorted particle p's row begins in its chunk's buffer
    begins_near = np.zeros(n, dtype=np.int64)
    bufs = [np.empty(0, dtype=np.int32) for _ in range(chunks)]
    bufs_near = [np.empty(0, dtype=np.int32) for _ in range(chunks)]
    for c in prange(chunks):
        p0 = c * n // chunks
        p1 = (c + 1) * n // chunks
        rows = 0
        for p in range(p0, p1):
            if wanted[order[p]]:
                rows += 1
        buf = np.empty(FIRST_ROOM_PER_ROW * rows, dtype=np.int32)
        buf_near = np.empty(FIRST_ROOM_PER_ROW * rows if near_radius > 0.0 else 0, dtype=np.int32)
        pos = 0
        pos_near = 0
        for p in range(p0, p1):
            begins[p] = pos
            begins_near[p] = pos_near
            if wanted[order[p]]:
                buf, pos, buf_near, pos_near = _visit(xs, order, p, radius, near_radius, reach, reach2, origin, cell,
                                                      ncell, cell_start, buf, pos, buf_near, pos_near)
            counts[order[p] + 1] = pos - begins[p]
            counts_near[order[p] + 1] = pos_near - begins_near[p]
        bufs[c] = buf
        bufs_near[c] = buf_near
    index, index_near = _rows_from_counts(counts, counts_near)
    for c in prange(chunks):
        buf = bufs[c]
        buf_near = bufs_near[c]
        for p in range((c * n) // chunks, ((c + 1) * n) // chunks):
            i = order[p]
            for k in range(counts[i + 1] - counts[i]):
                index[counts[i] + k] = buf[begins[p] + k]
            for k in range(counts_near[i + 1] - counts_near[i]):
                index_near[counts_near[i] + k] = buf_near[begins_near[p] + k]
        bufs[c] = np.empty(0, dtype=np.int32)
        bufs_near[c] = np.empty(0, dtype=np.int32)
    return counts, index, counts_near, index_near


@njit(cache=True, parallel=True)
def pairs_within(x, start, index, radius, near_radius):
    """The pairs of the CSR list ``(start, index)`` closer than ``radius`` (m) at the
    positions ``x``, and those closer than ``near_radius`` (m, not larger; 0 for none),
    each row in the list's order: ``(start, index, near_start, near_index)``.

    A step's list is built with a skin that covers the step's motion, so it holds
    every pair the stages might meet, up to twice the pairs of the radius in 3D once the
    water runs at the Courant limit (a skin of 0.6 l0 on 2.1 l0).  From the collision to
    the pressure correction the particles stand still at r*, and the stages in between
    need only these pairs; kept in order, their sums are the same to the bit.
    """
    n = start.shape[0] - 1
    radius2 = radius * radius
    near2 = near_radius * near_radius
    counts = np.zeros(n + 1, dtype=np.int64)
    counts_near = np.zeros(n + 1, dtype=np.int64)
    kept = np.empty(index.shape[0], dtype=np.uint8)  # 0 dropped, 1 within radius, 2 also within near_radius
    for i in prange(n):
        c = 0
        c_near = 0
        for k in range(start[i], start[i + 1]):
            r2 = distance2(x, i, index[k])
            code = 0
            if r2 < radius2:
                c += 1
                code = 1
                if r2 < near2:
                    c_near += 1
                    code = 2
            kept[k] = code
        counts[i + 1] = c
        counts_near[i + 1] = c_near
    out, out_near = _rows_from_counts(counts, counts_near)
    for i in prange(n):
        p = counts[i]
        q = counts_near[i]
        for k in range(start[i], start[i + 1]):
            if kept[k] > 0:
                out[p] = index[k]
                p += 1
                if kept[k] == 2:
                    out_near[q] = index[k]
                    q += 1
    return counts, out, counts_near, out_near

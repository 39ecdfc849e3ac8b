"""Cell-aggregation multigrid: a V-cycle preconditioner for the PPE, built from the
unknowns' positions and compiled with numba.

The PPE's unknowns are particles, so a coarse level can come from geometry instead of
from the matrix: the unknowns inside one cubic cell of edge ``h`` form one aggregate
(about 4 particles in 2D and 8 in 3D at h = 2 l0), and every coarser level doubles
the cell.  The coarse operator is Galerkin's A_c = T^T A T with T the piecewise-constant
aggregation (T[i, agg(i)] = 1).  Building the whole hierarchy costs a sort and one pass
over the non-zeros per level, so it is rebuilt for every step's matrix; pyamg's
algebraic setup cost as much as the whole Jacobi solve (docs/performance.md).

An unsmoothed aggregate's correction is too weak by itself, so it is scaled up
(``scale`` about 1.5, over-correction) and surrounded by weighted-Jacobi sweeps.  The
V-cycle is a fixed linear operator (fixed sweeps, exact coarsest solve), which is
what a Krylov method needs of a preconditioner.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

from mpsframe.stages.solver.numba_kernels import row_dot


class Hierarchy(NamedTuple):
    """The coarse levels of one matrix, in flat arrays; level 0 is the matrix itself,
    which the caller keeps (no copy).

    ``ip``/``ix``/``dv``: CSR arrays (row pointers relative to the level's own non-zeros)
    of levels 1..L-1, sliced by ``ip_off``/``nz_off``; ``inv_diag``: 1 / a_ii of levels
    0..L-1 and ``agg``/``members``: the level-(k+1) row of each row of level k and the
    rows grouped by aggregate, all sliced by ``row_off`` (L + 2 entries, the coarsest
    level L included); ``mstart``: where each aggregate's rows start in ``members``,
    sliced by ``ms_off``; ``coarse_inv``: the dense inverse of level L.
    """

    ip: np.ndarray
    ip_off: np.ndarray
    ix: np.ndarray
    dv: np.ndarray
    nz_off: np.ndarray
    inv_diag: np.ndarray
    agg: np.ndarray
    mstart: np.ndarray
    ms_off: np.ndarray
    members: np.ndarray
    row_off: np.ndarray
    coarse_inv: np.ndarray


@njit(cache=True)
def cell_aggregates(pos, h):
    """Group the points ``pos`` (n, dim; m) by the cubic cell of edge ``h`` (m) that holds
    them.  Returns (agg, m, mstart, members): the aggregate of each point, their number,
    and each aggregate's points (members[mstart[I]:mstart[I + 1]]).  The cells start a
    quarter cell below the lowest point, so the points of a lattice of spacing h/2 lie
    inside cells, not on their faces where round-off would split them."""
    n, dim = pos.shape
    lo = np.empty(dim)
    span = np.ones(dim, dtype=np.int64)
    for d in range(dim):
        lo[d] = pos[:, d].min() - 0.25 * h
        span[d] = np.int64((pos[:, d].max() - lo[d]) / h) + 1
    key = np.zeros(n, dtype=np.int64)
    for i in range(n):
        k = 0
        for d in range(dim):
            k = k * span[d] + np.int64((pos[i, d] - lo[d]) / h)
        key[i] = k
    members = np.argsort(key, kind="mergesort")
    agg = np.empty(n, dtype=np.int64)
    mstart = np.empty(n + 1, dtype=np.int64)
    m = 0
    for q in range(n):
        i = members[q]
        if q == 0 or key[i] != key[members[q - 1]]:
            mstart[m] = q
            m += 1
        agg[i] = m - 1
    mstart[m] = n
    return agg, m, mstart[: m + 1].copy(), members


@njit(cache=True)
def galerkin_coarse(indptr, indices, data, agg, m, mstart, members):
    """A_c = T^T A T: entry (I, J) is the sum of a_ij over i in aggregate I and j in J.
    Returns the CSR arrays (indptr, indices, data) of the m x m coarse matrix."""
    nnz = indptr[-1]
    c_indptr = np.zeros(m + 1, dtype=np.int64)
    c_indices = np.empty(nnz, dtype=np.int64)
    c_data = np.empty(nnz)
    where = np.full(m, -1, dtype=np.int64)  # position of column J in the current row
    pos = 0
    for I in range(m):
        row_start = pos
        for q in range(mstart[I], mstart[I + 1]):
            i = members[q]
            for k in range(indptr[i], indptr[i + 1]):
                J = agg[indices[k]]
                if where[J] < row_start:
                    where[J] = pos
                    c_indices[pos] = J
                    c_data[pos] = data[k]
                    pos += 1
                else:
                    c_data[where[J]] += data[k]
        c_indptr[I + 1] = pos
    return c_indptr, c_indices[:pos].copy(), c_data[:pos].copy()


@njit(cache=True)
def centroids(pos, m, mstart, members):
    """The mean position (m) of each aggregate's points: the next level's points."""
    dim = pos.shape[1]
    out = np.zeros((m, dim))
    for I in range(m):
        for q in range(mstart[I], mstart[I + 1]):
            for d in range(dim):
                out[I, d] += pos[members[q], d]
        count = mstart[I + 1] - mstart[I]
        for d in range(dim):
            out[I, d] /= count
    return out


@njit(cache=True, parallel=True)
def _diagonal_inverse(indptr, indices, data):
    n = indptr.shape[0] - 1
    out = np.empty(n)
    for i in prange(n):
        diag = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i:
                diag += data[k]
        out[i] = 1.0 / diag
    return out


def build_hierarchy(indptr, indices, data, pos, cell_m: float, max_coarse: int) -> Hierarchy:
    """Coarsen the n x n CSR matrix (rows at ``pos``, m) by cells of edge ``cell_m`` (m),
    doubling the cell per level, until at most ``max_coarse`` rows are left."""
    ip, ix, dv = [indptr], [indices], [data]
    aggs, mstarts, members = [], [], []
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    h = cell_m
    while ip[-1].shape[0] - 1 > max_coarse:
        n = ip[-1].shape[0] - 1
        agg, m, mstart, mem = cell_aggregates(pos, h)
        h *= 2.0
        if m > 0.8 * n:  # too few points per cell to pay for a level: coarser cells first
            continue
        c_ip, c_ix, c_dv = galerkin_coarse(ip[-1], ix[-1], dv[-1], agg, m, mstart, mem)
        pos = centroids(pos, m, mstart, mem)
        aggs.append(agg)
        mstarts.append(mstart)
        members.append(mem)
        ip.append(c_ip)
        ix.append(c_ix)
        dv.append(c_dv)
    levels = len(aggs)
    n_coarse = ip[-1].shape[0] - 1
    dense = sp.csr_matrix((dv[-1], ix[-1], ip[-1]), shape=(n_coarse, n_coarse)).toarray()  # sums duplicates
    try:
        coarse_inv = np.linalg.inv(dense)
    except np.linalg.LinAlgError:  # a singular coarsest level still gives a usable preconditioner
        coarse_inv = np.linalg.pinv(dense)
    rows = [p.shape[0] - 1 for p in ip]

    def offsets(sizes):
        return np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)

    def flat(arrays, dtype):
        return np.concatenate(arrays).astype(dtype, copy=False) if arrays else np.zeros(0, dtype=dtype)

    smoothed_coarse = range(1, levels)  # levels with a matrix of their own here
    return Hierarchy(
        ip=flat([ip[k] for k in smoothed_coarse], np.int64), ip_off=offsets([rows[k] + 1 for k in smoothed_coarse]),
        ix=flat([ix[k] for k in smoothed_coarse], np.int64), dv=flat([dv[k] for k in smoothed_coarse], np.float64),
        nz_off=offsets([int(ip[k][-1]) for k in smoothed_coarse]),
        inv_diag=flat([_diagonal_inverse(ip[k], ix[k], dv[k]) for k in range(levels)], np.float64),
        agg=flat(aggs, np.int64), mstart=flat(mstarts, np.int64),
        ms_off=offsets([rows[k + 1] + 1 for k in range(levels)]), members=flat(members, np.int64),
        row_off=offsets(rows), coarse_inv=coarse_inv,
    )


def hierarchy_bytes_estimate(dim: int, rows: int, cell_l0: float, re_l0: float, max_coarse: int) -> int:
    """Bytes of :func:`build_hierarchy`'s levels and of the V-cycle's three work vectors
    for ``rows`` unknowns on a full lattice of spacing l0 (an estimate for ``mpsframe
    check``): the first level holds cell_l0**dim unknowns per aggregate, each further level
    2**dim; an aggregate of edge H couples with 2 max(1, round(re / H)) + 1 aggregates per
    axis (re the Laplacian's radius)."""
    index_bytes = value_bytes = 8  # int64 / float64 entries of the flat arrays
    total, n, edge, per_aggregate = 0, rows, cell_l0, cell_l0 ** dim
    sizes = [rows]
    while n > max_coarse:
        m = max(1, int(n / per_aggregate))
        reach = 2 * max(1, round(re_l0 / edge)) + 1
        total += n * (value_bytes + 2 * index_bytes) + (m + 1) * index_bytes  # inv_diag, agg, members; mstart
        total += (m + 1) * index_bytes + m * reach ** dim * (index_bytes + value_bytes)  # the coarse level's CSR
        sizes.append(m)
        n, edge, per_aggregate = m, 2.0 * edge, 2 ** dim
    total += n * n * value_bytes  # the dense inverse of the coarsest level
    return total + 3 * sum(sizes) * value_bytes


# Each V-cycle operation is a serial loop over a range of rows.  A level of at least
# PARALLEL_ROWS rows runs it in chunks on every core; a smaller one runs it on the
# calling thread, where a parallel loop's start would cost more than the work (Case A
# at l0 = 0.05 m: 4,588 unknowns, about 30 loops per V-cycle).
PARALLEL_ROWS = 16384
CHUNKS = 64


@njit(cache=True)
def _smooth_from_zero_rows(x, b, inv_diag, omega, lo, hi):
    """One weighted-Jacobi sweep from x = 0: x = omega D^-1 b."""
    for i in range(lo, hi):
        x[i] = omega * inv_diag[i] * b[i]


@njit(cache=True)
def _product_rows(indptr, indices, data, x, out, lo, hi):
    for i in range(lo, hi):
        out[i] = row_dot(indptr, indices, data, x, i)


@njit(cache=True)
def _update_rows(x, b, ax, inv_diag, omega, lo, hi):
    """x += omega D^-1 (b - A x), with A x given."""
    for i in range(lo, hi):
        x[i] += omega * inv_diag[i] * (b[i] - ax[i])


@njit(cache=True)
def _residual_rows(indptr, indices, data, x, b, out, lo, hi):
    """out = b - A x."""
    for i in range(lo, hi):
        out[i] = b[i] - row_dot(indptr, indices, data, x, i)


@njit(cache=True)
def _restrict_rows(r, mstart, members, coarse_b, lo, hi):
    """coarse_b = T^T r: the sum of r over the rows of each aggregate (coarse rows lo..hi)."""
    for I in range(lo, hi):
        s = 0.0
        for q in range(mstart[I], mstart[I + 1]):
            s += r[members[q]]
        coarse_b[I] = s


@njit(cache=True)
def _prolong_rows(x, coarse_x, agg, scale, lo, hi):
    """x += scale T coarse_x."""
    for i in range(lo, hi):
        x[i] += scale * coarse_x[agg[i]]


@njit(cache=True)
def _dense_rows(inverse, b, x, lo, hi):
    for i in range(lo, hi):
        s = 0.0
        for j in range(b.shape[0]):
            s += inverse[i, j] * b[j]
        x[i] = s


@njit(cache=True, parallel=True)
def _chunks_smooth_from_zero(x, b, inv_diag, omega):
    n = x.shape[0]
    for c in prange(CHUNKS):
        _smooth_from_zero_rows(x, b, inv_diag, omega, c * n // CHUNKS, (c + 1) * n // CHUNKS)


@njit(cache=True, parallel=True)
def _chunks_product(indptr, indices, data, x, out):
    n = out.shape[0]
    for c in prange(CHUNKS):
        _product_rows(indptr, indices, data, x, out, c * n // CHUNKS, (c + 1) * n // CHUNKS)


@njit(cache=True, parallel=True)
def _chunks_update(x, b, ax, inv_diag, omega):
    n = x.shape[0]
    for c in prange(CHUNKS):
        _update_rows(x, b, ax, inv_diag, omega, c * n // CHUNKS, (c + 1) * n // CHUNKS)


@njit(cache=True, parallel=True)
def _chunks_residual(indptr, indices, data, x, b, out):
    n = out.shape[0]
    for c in prange(CHUNKS):
        _residual_rows(indptr, indices, data, x, b, out, c * n // CHUNKS, (c + 1) * n // CHUNKS)


@njit(cache=True, parallel=True)
def _chunks_restrict(r, mstart, members, coarse_b):
    m = coarse_b.shape[0]
    for c in prange(CHUNKS):
        _restrict_rows(r, mstart, members, coarse_b, c * m // CHUNKS, (c + 1) * m // CHUNKS)


@njit(cache=True, parallel=True)
def _chunks_prolong(x, coarse_x, agg, scale):
    n = x.shape[0]
    for c in prange(CHUNKS):
        _prolong_rows(x, coarse_x, agg, scale, c * n // CHUNKS, (c + 1) * n // CHUNKS)


@njit(cache=True)
def _sweep(indptr, indices, data, inv_diag, x, b, t, omega, parallel):
    """x += omega D^-1 (b - A x)."""
    n = x.shape[0]
    if parallel:
        _chunks_product(indptr, indices, data, x, t)
        _chunks_update(x, b, t, inv_diag, omega)
    else:
        _product_rows(indptr, indices, data, x, t, 0, n)
        _update_rows(x, b, t, inv_diag, omega, 0, n)


@njit(cache=True)
def _descend(indptr, indices, data, inv_diag, x, b, t, mstart, members, coarse_b, omega, sweeps):
    """Smooth A x = b from x = 0, then restrict its residual: coarse_b = T^T (b - A x)."""
    n = x.shape[0]
    parallel = n >= PARALLEL_ROWS
    if parallel:
        _chunks_smooth_from_zero(x, b, inv_diag, omega)
    else:
        _smooth_from_zero_rows(x, b, inv_diag, omega, 0, n)
    for _ in range(sweeps - 1):
        _sweep(indptr, indices, data, inv_diag, x, b, t, omega, parallel)
    if parallel:
        _chunks_residual(indptr, indices, data, x, b, t)
        _chunks_restrict(t, mstart, members, coarse_b)
    else:
        _residual_rows(indptr, indices, data, x, b, t, 0, n)
        _restrict_rows(t, mstart, members, coarse_b, 0, coarse_b.shape[0])


@njit(cache=True)
def _ascend(indptr, indices, data, inv_diag, x, b, t, agg, coarse_x, omega, sweeps, scale):
    """Add the scaled coarse correction, x += scale T coarse_x, then smooth A x = b."""
    n = x.shape[0]
    parallel = n >= PARALLEL_ROWS
    if parallel:
        _chunks_prolong(x, coarse_x, agg, scale)
    else:
        _prolong_rows(x, coarse_x, agg, scale, 0, n)
    for _ in range(sweeps):
        _sweep(indptr, indices, data, inv_diag, x, b, t, omega, parallel)


@njit(cache=True)
def v_cycle(indptr, indices, data, ip, ip_off, ix, dv, nz_off, inv_diag, agg, mstart, ms_off, members, row_off,
            coarse_inv, r, z, xw, bw, tw, omega, sweeps, scale):
    """z = M^-1 r for the matrix (indptr, indices, data) and its coarse levels: one
    V-cycle, ``sweeps`` weighted-Jacobi sweeps before and after each coarse correction.
    ``xw``, ``bw``, ``tw``: work vectors of row_off[-1] entries."""
    levels = row_off.shape[0] - 2
    if levels == 0:
        _dense_rows(coarse_inv, r, z, 0, z.shape[0])
        return
    for k in range(levels):
        a, e, c = row_off[k], row_off[k + 1], row_off[k + 2]
        x, b = (z, r) if k == 0 else (xw[a:e], bw[a:e])
        mst, mem, dinv = mstart[ms_off[k]:ms_off[k + 1]], members[a:e], inv_diag[a:e]
        if k == 0:
            _descend(indptr, indices, data, dinv, x, b, tw[a:e], mst, mem, bw[e:c], omega, sweeps)
        else:
            _descend(ip[ip_off[k - 1]:ip_off[k]], ix[nz_off[k - 1]:nz_off[k]], dv[nz_off[k - 1]:nz_off[k]],
                     dinv, x, b, tw[a:e], mst, mem, bw[e:c], omega, sweeps)
    _dense_rows(coarse_inv, bw[row_off[levels]:row_off[levels + 1]], xw[row_off[levels]:row_off[levels + 1]], 0,
                row_off[levels + 1] - row_off[levels])
    for k in range(levels - 1, -1, -1):
        a, e, c = row_off[k], row_off[k + 1], row_off[k + 2]
        x, b = (z, r) if k == 0 else (xw[a:e], bw[a:e])
        if k == 0:
            _ascend(indptr, indices, data, inv_diag[a:e], x, b, tw[a:e], agg[a:e], xw[e:c], omega, sweeps, scale)
        else:
            _ascend(ip[ip_off[k - 1]:ip_off[k]], ix[nz_off[k - 1]:nz_off[k]], dv[nz_off[k - 1]:nz_off[k]],
                    inv_diag[a:e], x, b, tw[a:e], agg[a:e], xw[e:c], omega, sweeps, scale)


@njit(cache=True)
def v_cycle_of(indptr, indices, data, h, r, z, xw, bw, tw, omega, sweeps, scale):
    """:func:`v_cycle` with the hierarchy ``h`` passed as one :class:`Hierarchy`."""
    v_cycle(indptr, indices, data, h.ip, h.ip_off, h.ix, h.dv, h.nz_off, h.inv_diag, h.agg, h.mstart, h.ms_off,
            h.members, h.row_off, h.coarse_inv, r, z, xw, bw, tw, omega, sweeps, scale)

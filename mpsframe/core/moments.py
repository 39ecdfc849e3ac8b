"""The corrective matrix (Khayyer & Gotoh 2011) of the consistent gradient and
Laplacian, M = sum_j w_j r_ij (x) r_ij, and the solve M q = b: 2 x 2 or 3 x 3, held as
the tuple (xx, xy, xz, yy, yz, zz) in registers — a heap-allocated array and a LAPACK
call per particle cost more than the neighbour sums that fill them.
"""
from __future__ import annotations

from numba import njit


ZERO_MOMENT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, inline="always")
def add_outer_product(m, w, dx, dy, dz):
    """m + w r (x) r, r = (dx, dy, dz) (dz = 0 in 2D)."""
    return (m[0] + w * dx * dx, m[1] + w * dx * dy, m[2] + w * dx * dz,
            m[3] + w * dy * dy, m[4] + w * dy * dz, m[5] + w * dz * dz)


@njit(cache=True, inline="always")
def solve_moment_system(dim, m, scale, bx, by, bz, min_det):
    """(q_x, q_y, q_z, solved): (scale M)^-1 b by cofactors when det(scale M) >
    ``min_det``, else (b, False) — the uncorrected value.  In 2D only the xy block is
    used and q_z = 0."""
    mxx, mxy, mxz, myy, myz, mzz = scale * m[0], scale * m[1], scale * m[2], scale * m[3], scale * m[4], scale * m[5]
    if dim == 2:
        det = mxx * myy - mxy * mxy
        if det > min_det:
            return (myy * bx - mxy * by) / det, (-mxy * bx + mxx * by) / det, 0.0, True
        return bx, by, 0.0, False
    cxx = myy * mzz - myz * myz
    cxy = mxz * myz - mxy * mzz
    cxz = mxy * myz - mxz * myy
    det = mxx * cxx + mxy * cxy + mxz * cxz
    if det > min_det:
        cyy = mxx * mzz - mxz * mxz
        cyz = mxy * mxz - mxx * myz
        czz = mxx * myy - mxy * mxy
        return ((cxx * bx + cxy * by + cxz * bz) / det, (cxy * bx + cyy * by + cyz * bz) / det,
                (cxz * bx + cyz * by + czz * bz) / det, True)
    return bx, by, bz, False

"""Small symmetric solves for the corrective matrices (Khayyer & Gotoh 2011) of the
consistent gradient and Laplacian: M q = b with M = sum_j r_ij (x) r_ij W / r^2,
2 x 2 or 3 x 3, held in scalars (a heap-allocated array and a LAPACK call per particle
cost more than the neighbour sums that fill them).
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def solve_moment_system(dim, mxx, mxy, mxz, myy, myz, mzz, bx, by, bz, min_det):
    """(q_x, q_y, q_z, solved): M^-1 b by cofactors when det M > ``min_det``, else
    (b, False) — the uncorrected value.  In 2D only the xy block and q_z = 0 are used."""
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

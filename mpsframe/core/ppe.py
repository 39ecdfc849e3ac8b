"""Assembly of the pressure Poisson equation as a CSR matrix — SPEC eq. (6), (10), (13).

Unknowns are the fluid particles that are not on the free surface (P = 0 there, a
Dirichlet condition).  Wall particles carry no unknown: their pressure seen from a
fluid particle i is P_i + b_ij (:mod:`mpsframe.core.boundary`), so they enter the
Laplacian of row i as a known term.  The system is the SPD matrix

    M_ii = c max(sum_{fluid j} W_ij, n0/4) + q,
    M_ij = -c W_ij,   rhs_i = -s_i + c sum_{wall j} W_ij b_ij

for ``lap P - q P = s`` with ``c = 2D/(n0 lambda)`` (eq. 6) and ``q = rho*alpha/dt^2``
the quasi-compressibility.  The floor n0/4 on the fluid part of the diagonal keeps the
row of a particle in a thin film on a wall (few fluid neighbours, many wall ones)
well posed: it treats the missing fluid neighbours as air at P = 0.  Any particle with
a quarter of a full neighbourhood of fluid — an interior corner included — is
unaffected.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numba.types import Tuple

from mpsframe.core.boundary import wall_pressure_offset
from mpsframe.core.fields import FLUID
from mpsframe.core.kernels import kernel_weight
from mpsframe.core.moments import ZERO_MOMENT, add_outer_product, solve_moment_system
from mpsframe.core.operators import coordinate, distance2
from mpsframe.core.signatures import B, F1, F2, F8, I1, I32, I64, KIND, WEIGHT, njit_on_first_call

# assemble_ppe_corrected: chunks of rows, each with its own scratch arrays
ASSEMBLY_CHUNKS = 256


@njit(cache=True)
def number_unknowns(ptype, surface, row_of):
    """row_of[i] = row of particle i in the PPE, or -1; returns (n_rows, particle_of_row)."""
    n = ptype.shape[0]
    rows = 0
    for i in range(n):
        if ptype[i] == FLUID and not surface[i]:
            row_of[i] = rows
            rows += 1
        else:
            row_of[i] = -1
    particle_of_row = np.empty(rows, dtype=np.int64)
    for i in range(n):
        if row_of[i] >= 0:
            particle_of_row[row_of[i]] = i
    return rows, particle_of_row


@njit(cache=True, parallel=True)
def allocate_rows(x, row_of, particle_of_row, nbr_start, nbr_index, r2max):
    """CSR row pointers for one diagonal plus every unknown neighbour within sqrt(r2max),
    and the empty (indices, data, rhs) arrays to fill."""
    rows = particle_of_row.shape[0]
    counts = np.zeros(rows + 1, dtype=np.int64)
    for r in prange(rows):
        i = particle_of_row[r]
        c = 1
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            if row_of[j] >= 0 and distance2(x, i, j) < r2max:
                c += 1
        counts[r + 1] = c
    for r in range(rows):
        counts[r + 1] += counts[r]
    nnz = counts[rows]
    return counts, np.empty(nnz, dtype=np.int32), np.empty(nnz, dtype=np.float64), np.empty(rows, dtype=np.float64)


@njit(cache=True, inline="always")
def add_coupling(x, v, ptype, normal, row_of, i, j, w, diag, b, pos, indices, data, rho, g, dt):
    """Add the coupling w (= c W_ij) of row i to neighbour j: a fluid neighbour adds w to
    the diagonal and, when it is an unknown, -w off the diagonal (a surface neighbour has
    P = 0); a wall neighbour adds w b_ij to the right-hand side.  Returns the updated
    (diag, rhs, next free position of the row)."""
    if ptype[j] == FLUID:
        diag += w
        if row_of[j] >= 0:
            indices[pos] = row_of[j]
            data[pos] = -w
            pos += 1
    else:
        b += w * wall_pressure_offset(x, v, normal, i, j, rho, g, dt)
    return diag, b, pos


@njit_on_first_call(Tuple((I64, I32, F1, F1))(F2, F2, I1, F2, I64, I64, I64, I32, KIND, WEIGHT, F8, F8, F8, F1, F8, F1, F8, F8), cache=True, parallel=True)
def assemble_ppe(x, v, ptype, normal, row_of, particle_of_row, nbr_start, nbr_index, kind, weight, re, coef, diag_extra, source, rho, g, dt, n0):
    """Build (indptr, indices, data, rhs) of M p = rhs (see module docstring)."""
    rows = particle_of_row.shape[0]
    re2 = re * re
    counts, indices, data, rhs = allocate_rows(x, row_of, particle_of_row, nbr_start, nbr_index, re2)
    for r in prange(rows):
        i = particle_of_row[r]
        pos = counts[r] + 1
        diag = 0.0
        b = -source[i]
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            r2 = distance2(x, i, j)
            if r2 >= re2:
                continue
            w = coef * kernel_weight(kind, weight, math.sqrt(r2), re)
            diag, b, pos = add_coupling(x, v, ptype, normal, row_of, i, j, w, diag, b, pos, indices, data, rho, g, dt)
        floor = 0.25 * coef * n0
        if diag < floor:
            diag = floor
        diag += diag_extra
        indices[counts[r]] = r
        data[counts[r]] = diag
        rhs[r] = b
    return counts, indices, data, rhs


@njit(cache=True, parallel=True)
def scatter_pressure(solution, row_of, clamp_negative, p):
    """p_i = solution[row_of[i]] for PPE rows, 0 elsewhere (surface, dummy).

    ``clamp_negative`` sets negative pressures to 0, the usual MPS choice that keeps
    the tensile instability of particle methods out of free-surface flows.
    """
    for i in prange(p.shape[0]):
        r = row_of[i]
        if r >= 0:
            val = solution[r]
            if clamp_negative and val < 0.0:
                val = 0.0
            p[i] = val
        else:
            p[i] = 0.0


@njit(cache=True)
def gather_pressure(p, particle_of_row, out):
    """Initial guess for the solver: last step's pressure of each row's particle."""
    for r in range(particle_of_row.shape[0]):
        out[r] = p[particle_of_row[r]]


@njit(cache=True, inline="always")
def _corrected_coupling(sep, k, w_lap, w_grad, qx, qy, qz, coef, coef_grad, rg2):
    """(c W(r_ij), c (q.r_ij) (D/n0g) W_g/|r_ij|^2) of the row's pair k (its offset and
    r^2 in ``sep``, its weights in ``w_lap`` and ``w_grad``, 0 outside each radius): the
    plain coupling of eq. (6) and the correction subtracted from it (see
    :func:`assemble_ppe_corrected`); no correction for a coincident pair."""
    plain = coef * w_lap[k]
    corr = 0.0
    if 0.0 < sep[k, 3] < rg2:
        qr = qx * sep[k, 0] + qy * sep[k, 1] + qz * sep[k, 2]
        corr = coef * coef_grad * qr * w_grad[k] / sep[k, 3]
    return plain, corr


@njit_on_first_call(Tuple((I64, I32, F1, F1))(F2, F2, I1, F2, I64, I64, I64, I32, KIND, WEIGHT, F8, F8, F8, F8, F8, F1, F8, F1, F8, F8, B), cache=True, parallel=True)
def assemble_ppe_corrected(x, v, ptype, normal, row_of, particle_of_row, nbr_start, nbr_index, kind, weight, re, coef,
                           re_grad, coef_grad, diag_extra, source, rho, g, dt, n0, limited):
    """PPE with a first-order-consistent Laplacian: the weights of eq. (6) minus their
    first moment times the corrected gradient (Khayyer & Gotoh 2011 corrective matrix),

        L_i P = sum_j a_ij (P_j - P_i),
        a_ij = c W(r_ij) - c (C_i m_i).(r_j - r_i) (D/n0g) W_g(r_ij)/|r_ij|^2,
        m_i = sum_j (r_j - r_i) W(r_ij),  C_i = [D/n0g sum_j r_ij (x) r_ij / |r_ij|^2 W_g]^-1,

    so L_i of any linear field is 0 on any particle arrangement — the plain eq. (6) is
    exact only on a symmetric one, and its error on a sheared lattice turns the
    hydrostatic pressure into a force that feeds the shear.  The matrix is not
    symmetric: use a BiCGSTAB-type solver.  Walls enter through b_ij as in
    :func:`assemble_ppe`; the n0/4 floor applies to the plain part of the diagonal.

    ``limited``: scale row i's correction by the largest theta in [0, 1] that leaves no
    fluid coupling a_ij negative.  Where a one-sided stencil (the free surface) would
    turn couplings negative — in 3D enough of them to make diagonals negative and stall
    BiCGSTAB — the row moves towards eq. (6); where the correction is small (the
    interior of a sheared lattice) it stays exact.
    """
    rows = particle_of_row.shape[0]
    dim = x.shape[1]
    r_max = re if re > re_grad else re_grad
    rm2 = r_max * r_max
    re2 = re * re
    rg2 = re_grad * re_grad
    counts, indices, data, rhs = allocate_rows(x, row_of, particle_of_row, nbr_start, nbr_index, rm2)
    # a row's pairs are read three times (moments, limiter, couplings): each chunk of rows
    # keeps one row's offsets and kernel weights in scratch arrays, so distances and
    # weights are computed once, in the same arithmetic as before
    chunks = min(ASSEMBLY_CHUNKS, max(1, rows // 64))
    for c in prange(chunks):
        r0 = c * rows // chunks
        r1 = (c + 1) * rows // chunks
        longest = 0
        for r in range(r0, r1):
            i = particle_of_row[r]
            longest = max(longest, nbr_start[i + 1] - nbr_start[i])
        sep = np.empty((longest, 4))  # dx, dy, dz, r^2 of each pair of the row
        w_lap = np.empty(longest)  # W(r_ij) within re, else 0
        w_grad = np.empty(longest)  # W_g(r_ij) within re_grad (and r_ij > 0), else 0
        for r in range(r0, r1):
            i = particle_of_row[r]
            first = nbr_start[i]
            count = nbr_start[i + 1] - first
            m0 = m1 = m2 = 0.0  # sum_j r_ij W(r_ij), the first moment of eq. (6)'s weights
            mom = ZERO_MOMENT  # the corrective matrix, before coef_grad
            w_fluid = 0.0
            for k in range(count):
                j = nbr_index[first + k]
                r2 = distance2(x, i, j)
                dx = x[j, 0] - x[i, 0]
                dy = x[j, 1] - x[i, 1]
                dz = coordinate(x, j, 2) - coordinate(x, i, 2)
                sep[k, 0] = dx
                sep[k, 1] = dy
                sep[k, 2] = dz
                sep[k, 3] = r2
                w_lap[k] = kernel_weight(kind, weight, math.sqrt(r2), re) if r2 < re2 else 0.0
                w_grad[k] = kernel_weight(kind, weight, math.sqrt(r2), re_grad) if 0.0 < r2 < rg2 else 0.0
                if r2 <= 0.0:
                    continue
                if r2 < re2:
                    if ptype[j] == FLUID:
                        w_fluid += w_lap[k]
                    m0 += dx * w_lap[k]
                    m1 += dy * w_lap[k]
                    m2 += dz * w_lap[k]
                if r2 < rg2:
                    mom = add_outer_product(mom, w_grad[k] / r2, dx, dy, dz)
            # q = C_i m_i; no correction where the matrix is nearly singular (det below 0.05^(D/2))
            qx, qy, qz, solved = solve_moment_system(dim, mom, coef_grad, m0, m1, m2, 0.05 ** (dim / 2))
            if not solved:
                qx = qy = qz = 0.0
            theta = 1.0
            if limited:
                for k in range(count):
                    if ptype[nbr_index[first + k]] != FLUID:
                        continue
                    plain, corr = _corrected_coupling(sep, k, w_lap, w_grad, qx, qy, qz, coef, coef_grad, rg2)
                    if corr > plain and plain < theta * corr:
                        theta = plain / corr if plain > 0.0 else 0.0
            pos = counts[r] + 1
            diag = 0.0
            b = -source[i]
            for k in range(count):
                if sep[k, 3] >= rm2:
                    continue
                plain, corr = _corrected_coupling(sep, k, w_lap, w_grad, qx, qy, qz, coef, coef_grad, rg2)
                diag, b, pos = add_coupling(x, v, ptype, normal, row_of, i, nbr_index[first + k], plain - theta * corr,
                                            diag, b, pos, indices, data, rho, g, dt)
            floor = 0.25 * n0 - w_fluid
            if floor > 0.0:
                diag += coef * floor
            indices[counts[r]] = r
            data[counts[r]] = diag + diag_extra
            rhs[r] = b
    return counts, indices, data, rhs

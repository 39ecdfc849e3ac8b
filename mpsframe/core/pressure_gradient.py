"""The pairwise pressure gradients (SPEC §1), one kernel for the two stages that sum a
pressure difference along each neighbour pair:

    <grad P>_i = D/n0 sum_j (P_ref + P_j)/|r_ij|^2 (r_j - r_i) W(r_ij)

with P_ref = P_i for the paper's momentum-conserving form, eq. (4) (``SUM_WITH_SELF``),
and P_ref = -P_min,i for Koshizuka & Oka's repulsive form (``MINUS_LOWEST``), P_min,i
the lowest pressure among i and its neighbours; the caller passes coef = D/n0.  Wall
and dummy neighbours enter with the pressure of the wall model
(:mod:`mpsframe.core.boundary`).
"""
from __future__ import annotations

import math

from numba import prange
from numba.types import int64, void

from mpsframe.core.boundary import lowest_pressure_seen, pressure_seen
from mpsframe.core.fields import FLUID
from mpsframe.core.kernels import kernel_weight
from mpsframe.core.operators import distance2
from mpsframe.core.signatures import F1, F2, F8, I1, I32, I64, KIND, WEIGHT, njit_on_first_call

SUM_WITH_SELF = 0  # (P_i + P_j): eq. (4), antisymmetric between fluid pairs
MINUS_LOWEST = 1  # (P_j - P_min,i): Koshizuka & Oka (1996), repulsive only


@njit_on_first_call(void(F2, F2, F1, I1, F2, I64, I32, KIND, WEIGHT, F8, F8, F8, F1, F8, int64, F2), cache=True, parallel=True)
def pairwise_pressure_gradient(x, v, p, ptype, normal, nbr_start, nbr_index, kind, weight, re, coef, rho, g, dt,
                               reference, out):
    """grad P (Pa/m) of every fluid particle into ``out``; other rows are set to 0."""
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        if ptype[i] != FLUID:
            continue
        if reference == MINUS_LOWEST:
            p_ref = -lowest_pressure_seen(x, v, p, ptype, normal, i, nbr_start, nbr_index, re2, rho, g, dt)
        else:
            p_ref = p[i]
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            r2 = distance2(x, i, j)
            if r2 < re2 and r2 > 0.0:
                c = (p_ref + pressure_seen(x, v, p, ptype, normal, i, j, rho, g, dt)) / r2 \
                    * kernel_weight(kind, weight, math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += c * (x[j, d] - x[i, d])
        for d in range(dim):
            out[i, d] *= coef

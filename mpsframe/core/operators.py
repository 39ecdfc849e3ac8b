"""MPS particle-interaction operators (SPEC §1), generic in D and in the kernel.

Every operator takes the weight function ``weight(r, re)`` as an argument (a compiled
numba function chosen by the kernel stage), so one cached compilation serves every
kernel choice.  Sums run over the CSR neighbour list; distances come from the current
positions.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numba.types import void

from mpsframe.core.fields import FLUID
from mpsframe.core.kernels import kernel_weight
from mpsframe.core.signatures import F1, F2, F8, I1, I32, I64, KIND, WEIGHT, njit_on_first_call


@njit(cache=True, inline="always")
def distance2(x, i, j):
    s = 0.0
    for d in range(x.shape[1]):
        dx = x[j, d] - x[i, d]
        s += dx * dx
    return s


@njit(cache=True, inline="always")
def coordinate(x, i, a):
    """x[i, a] (m), or 0 for an axis the scene does not have (D = 2 has no z)."""
    return x[i, a] if a < x.shape[1] else 0.0


@njit_on_first_call(void(F2, I64, I32, KIND, WEIGHT, F8, F1), cache=True, parallel=True)
def compute_number_density(x, nbr_start, nbr_index, kind, weight, re, out):
    """n_i = sum_j W(|r_j - r_i|) over all neighbours — SPEC eq. (5)."""
    re2 = re * re
    for i in prange(x.shape[0]):
        s = 0.0
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            r2 = distance2(x, i, j)
            if r2 < re2:
                s += kernel_weight(kind, weight, math.sqrt(r2), re)
        out[i] = s


@njit_on_first_call(void(F2, F2, I1, I64, I32, KIND, WEIGHT, F8, F8, F2), cache=True, parallel=True)
def compute_laplacian_vector(x, u, ptype, nbr_start, nbr_index, kind, weight, re, coef, out):
    """<lap u>_i = coef * sum_j (u_j - u_i) W, coef = 2D/(n0 lambda) — SPEC eq. (6).

    Evaluated for fluid particles; walls and dummies carry their own velocity (zero but
    for a lifting gate), which makes the viscous term no-slip.  Non-fluid rows are set to 0.
    """
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        if ptype[i] != FLUID:
            continue
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            r2 = distance2(x, i, j)
            if r2 < re2:
                w = kernel_weight(kind, weight, math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += (u[j, d] - u[i, d]) * w
        for d in range(dim):
            out[i, d] *= coef


@njit_on_first_call(void(F2, F2, I1, I64, I32, KIND, WEIGHT, F8, F8, F1), cache=True, parallel=True)
def compute_divergence(x, u, ptype, nbr_start, nbr_index, kind, weight, re, coef, out):
    """<div u>_i = coef * sum_j (u_j - u_i).(r_j - r_i)/|r_ij|^2 W, coef = D/n0.

    The gradient-type divergence model used in the mixed PPE source, SPEC eq. (13),
    over fluid neighbours only: the walls act through the pressure boundary condition
    (:mod:`mpsframe.core.boundary`), not through the source.  Non-fluid rows get 0.
    """
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        s = 0.0
        if ptype[i] == FLUID:
            for k in range(nbr_start[i], nbr_start[i + 1]):
                j = nbr_index[k]
                if ptype[j] != FLUID:
                    continue
                r2 = distance2(x, i, j)
                if r2 < re2 and r2 > 0.0:
                    w = kernel_weight(kind, weight, math.sqrt(r2), re)
                    dot = 0.0
                    for d in range(dim):
                        dot += (u[j, d] - u[i, d]) * (x[j, d] - x[i, d])
                    s += dot / r2 * w
        out[i] = coef * s


@njit_on_first_call(void(F2, I64, I32, KIND, WEIGHT, F8, F8, F2), cache=True, parallel=True)
def compute_asymmetry(x, nbr_start, nbr_index, kind, weight, re, coef, out):
    """F_i = coef * sum_j (r_i - r_j)/|r_ij| W, coef = D/n0 — SPEC eq. (15).

    All neighbours count (a missing neighbour is what makes F large at a surface).
    """
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            r2 = distance2(x, i, j)
            if r2 < re2 and r2 > 0.0:
                r = math.sqrt(r2)
                w = kernel_weight(kind, weight, r, re) / r
                for d in range(dim):
                    out[i, d] += (x[i, d] - x[j, d]) * w
        for d in range(dim):
            out[i, d] *= coef


@njit(cache=True)
def max_speed(v, ptype):
    """max |v| over fluid particles (m/s); NaN if any fluid velocity is not finite."""
    m = 0.0
    for i in range(v.shape[0]):
        if ptype[i] != FLUID:
            continue
        s = 0.0
        for d in range(v.shape[1]):
            s += v[i, d] * v[i, d]
        if not (s < np.inf):
            return np.nan
        if s > m:
            m = s
    return math.sqrt(m)

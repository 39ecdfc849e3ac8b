"""Corrected, momentum-conserving pressure gradient (CMPS) of Khayyer & Gotoh (2008):

    <grad P>_i = D/n0 sum_j [(P_i + P_j) - (Pmin_i + Pmin_j)] / |r_ij|^2 (r_j - r_i) W(r_ij)

with Pmin the lowest pressure in each particle's neighbourhood.  Pairwise
antisymmetric like eq. (4), but the background pressure no longer multiplies the
neighbour asymmetry, which removes the tangential instability of fluid sliding along
a wall lattice under eq. (4).  Usage: ``gradient: {type: cmps}``.
"""
from __future__ import annotations

import math

from numba import njit, prange

from mpsframe.core.fields import DUMMY, FLUID
from mpsframe.core.operators import distance2
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(cache=True, parallel=True)
def neighbourhood_min_pressure(x, p, ptype, nbr_start, nbr_index, re, out):
    re2 = re * re
    for i in prange(x.shape[0]):
        m = p[i]
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            if ptype[j] != DUMMY and p[j] < m and distance2(x, i, j) < re2:
                m = p[j]
        out[i] = m


@njit(cache=True, parallel=True)
def cmps_gradient(x, p, pmin, ptype, nbr_start, nbr_index, weight, re, coef, out):
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        if ptype[i] != FLUID:
            continue
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            if ptype[j] == DUMMY:
                continue
            r2 = distance2(x, i, j)
            if r2 < re2 and r2 > 0.0:
                c = ((p[i] + p[j]) - (pmin[i] + pmin[j])) / r2 * weight(math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += c * (x[j, d] - x[i, d])
        for d in range(dim):
            out[i, d] *= coef


@register
class CMPS(Stage):
    kind = "gradient"
    name = "cmps"
    reads = ("x", "p", "type")
    writes = ("grad_p",)

    def build(self, ctx: BuildContext):
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad
        scratch = {}

        def gradient(state, nbrs):
            pmin = scratch.get("pmin")
            if pmin is None or pmin.shape[0] != state.n:
                pmin = scratch["pmin"] = state["p"].copy()
            neighbourhood_min_pressure(state["x"], state["p"], state["type"], nbrs.start, nbrs.index, re, pmin)
            cmps_gradient(state["x"], state["p"], pmin, state["type"], nbrs.start, nbrs.index, weight, re, coef, state["grad_p"])

        return gradient

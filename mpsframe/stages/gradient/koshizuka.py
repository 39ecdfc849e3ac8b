"""Pressure gradient of Koshizuka & Oka (1996):

    <grad P>_i = D/n0 sum_j (P_j - P_min,i)/|r_ij|^2 (r_j - r_i) W(r_ij)

with P_min,i the lowest pressure among i and its neighbours; only repulsive, which
stabilises but does not conserve momentum.  Dummies are skipped.
Usage: ``gradient: {type: koshizuka}``.
"""
from __future__ import annotations

import math

from numba import njit, prange

from mpsframe.core.fields import DUMMY, FLUID
from mpsframe.core.operators import distance2
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(cache=True, parallel=True)
def koshizuka_gradient(x, p, ptype, nbr_start, nbr_index, weight, re, coef, out):
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        if ptype[i] != FLUID:
            continue
        pmin = p[i]
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            if ptype[j] != DUMMY and p[j] < pmin and distance2(x, i, j) < re2:
                pmin = p[j]
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            if ptype[j] == DUMMY:
                continue
            r2 = distance2(x, i, j)
            if r2 < re2 and r2 > 0.0:
                c = (p[j] - pmin) / r2 * weight(math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += c * (x[j, d] - x[i, d])
        for d in range(dim):
            out[i, d] *= coef


@register
class KoshizukaGradient(Stage):
    kind = "gradient"
    name = "koshizuka"
    reads = ("x", "p", "type")
    writes = ("grad_p",)

    def build(self, ctx: BuildContext):
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad

        def gradient(state, nbrs):
            koshizuka_gradient(state["x"], state["p"], state["type"], nbrs.start, nbrs.index, weight, re, coef, state["grad_p"])

        return gradient

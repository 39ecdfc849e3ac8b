"""Momentum-conserving pressure gradient of the paper — eq. (4):

    <grad P>_i = D/n0 sum_j (P_i + P_j)/|r_ij|^2 (r_j - r_i) W(r_ij)

Pairwise antisymmetric (the force of j on i equals minus that of i on j).  Dummy
particles carry no pressure and are skipped.  Usage: ``gradient: {type: conservative}``.
"""
from __future__ import annotations

import math

from numba import njit, prange

from mpsframe.core.fields import DUMMY, FLUID
from mpsframe.core.operators import distance2
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(cache=True, parallel=True)
def conservative_gradient(x, p, ptype, nbr_start, nbr_index, weight, re, coef, out):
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
                c = (p[i] + p[j]) / r2 * weight(math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += c * (x[j, d] - x[i, d])
        for d in range(dim):
            out[i, d] *= coef


@register
class Conservative(Stage):
    kind = "gradient"
    name = "conservative"
    reads = ("x", "p", "type")
    writes = ("grad_p",)

    def build(self, ctx: BuildContext):
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad

        def gradient(state, nbrs):
            conservative_gradient(state["x"], state["p"], state["type"], nbrs.start, nbrs.index, weight, re, coef, state["grad_p"])

        return gradient

"""Momentum-conserving pressure gradient of the paper — eq. (4):

    <grad P>_i = D/n0 sum_j (P_i + P_j)/|r_ij|^2 (r_j - r_i) W(r_ij)

Pairwise antisymmetric between fluid particles (the force of j on i equals minus that
of i on j).  Wall and dummy neighbours enter with the pressure of the wall model
(:mod:`mpsframe.core.boundary`).  Usage: ``gradient: {type: conservative}``.
"""
from __future__ import annotations

import math

from numba import njit, prange
from numba.types import void

from mpsframe.core.boundary import pressure_seen
from mpsframe.core.fields import FLUID
from mpsframe.core.operators import distance2
from mpsframe.core.kernels import kernel_weight
from mpsframe.core.signatures import F1, F2, F8, I1, I32, I64, KIND, WEIGHT
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(void(F2, F2, F1, I1, F2, I64, I32, KIND, WEIGHT, F8, F8, F8, F1, F8, F2), cache=True, parallel=True)
def conservative_gradient(x, v, p, ptype, normal, nbr_start, nbr_index, kind, weight, re, coef, rho, g, dt, out):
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
            if r2 < re2 and r2 > 0.0:
                c = (p[i] + pressure_seen(x, v, p, ptype, normal, i, j, rho, g, dt)) / r2 * kernel_weight(kind, weight, math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += c * (x[j, d] - x[i, d])
        for d in range(dim):
            out[i, d] *= coef


@register
class Conservative(Stage):
    kind = "gradient"
    name = "conservative"
    reads = ("x", "v", "p", "type", "normal")
    writes = ("grad_p",)

    def build(self, ctx: BuildContext):
        kernel_id = ctx.kernel_id
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad
        rho, g = ctx.rho, ctx.gravity

        def gradient(state, nbrs, dt):
            conservative_gradient(state["x"], state["v"], state["p"], state["type"], state["normal"], nbrs.start, nbrs.index, kernel_id, weight, re, coef, rho, g, dt, state["grad_p"])

        return gradient

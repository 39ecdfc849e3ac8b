"""Pressure gradient of Koshizuka & Oka (1996):

    <grad P>_i = D/n0 sum_j (P_j - P_min,i)/|r_ij|^2 (r_j - r_i) W(r_ij)

with P_min,i the lowest pressure among i and its neighbours; only repulsive, which
stabilises but does not conserve momentum.  Walls enter with the
wall model's pressure (:mod:`mpsframe.core.boundary`).
Usage: ``gradient: {type: koshizuka}``.
"""
from __future__ import annotations

import math

from numba import njit, prange
from numba.types import void

from mpsframe.core.boundary import lowest_pressure_seen, pressure_seen
from mpsframe.core.fields import FLUID
from mpsframe.core.operators import distance2
from mpsframe.core.kernels import kernel_weight
from mpsframe.core.signatures import F1, F2, F8, I1, I32, I64, KIND, WEIGHT
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(void(F2, F2, F1, I1, F2, I64, I32, KIND, WEIGHT, F8, F8, F8, F1, F8, F2), cache=True, parallel=True)
def koshizuka_gradient(x, v, p, ptype, normal, nbr_start, nbr_index, kind, weight, re, coef, rho, g, dt, out):
    re2 = re * re
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        if ptype[i] != FLUID:
            continue
        pmin = lowest_pressure_seen(x, v, p, ptype, normal, i, nbr_start, nbr_index, re2, rho, g, dt)
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            r2 = distance2(x, i, j)
            if r2 < re2 and r2 > 0.0:
                c = (pressure_seen(x, v, p, ptype, normal, i, j, rho, g, dt) - pmin) / r2 * kernel_weight(kind, weight, math.sqrt(r2), re)
                for d in range(dim):
                    out[i, d] += c * (x[j, d] - x[i, d])
        for d in range(dim):
            out[i, d] *= coef


@register
class KoshizukaGradient(Stage):
    kind = "gradient"
    name = "koshizuka"
    reads = ("x", "v", "p", "type", "normal")
    writes = ("grad_p",)

    def build(self, ctx: BuildContext):
        kernel_id = ctx.kernel_id
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad
        rho, g = ctx.rho, ctx.gravity

        def gradient(state, nbrs, dt):
            koshizuka_gradient(state["x"], state["v"], state["p"], state["type"], state["normal"], nbrs.start, nbrs.index, kernel_id, weight, re, coef, rho, g, dt, state["grad_p"])

        return gradient

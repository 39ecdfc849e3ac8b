"""Momentum-conserving pressure gradient of the paper — eq. (4):

    <grad P>_i = D/n0 sum_j (P_i + P_j)/|r_ij|^2 (r_j - r_i) W(r_ij)

Pairwise antisymmetric between fluid particles (the force of j on i equals minus that
of i on j).  Wall and dummy neighbours enter with the pressure of the wall model
(:mod:`mpsframe.core.boundary`).  Usage: ``gradient: {type: conservative}``.
"""
from __future__ import annotations

from mpsframe.core.pressure_gradient import SUM_WITH_SELF, pairwise_pressure_gradient
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class Conservative(Stage):
    kind = "gradient"
    name = "conservative"
    reads = ("x", "v", "p", "type", "normal")
    writes = ("grad_p",)
    pair_pressure = SUM_WITH_SELF  # P_i + P_j (eq. 4); a subclass may take another pair pressure

    def build(self, ctx: BuildContext):
        kernel_id = ctx.kernel_id
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad
        rho, g, pair_pressure = ctx.rho, ctx.gravity, self.pair_pressure

        def gradient(state, nbrs, dt):
            pairwise_pressure_gradient(state["x"], state["v"], state["p"], state["type"], state["normal"], nbrs.start,
                                       nbrs.index, kernel_id, weight, re, coef, rho, g, dt, pair_pressure, state["grad_p"])

        return gradient

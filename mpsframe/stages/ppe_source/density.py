"""Classic PPE source of Koshizuka & Oka: s_i = -rho/dt^2 (n*_i - n0)/n0 — eq. (10).

``relaxation`` scales the source (1 = eq. 10 as written); Koshizuka's textbook code
uses 0.2 to damp the pressure oscillation of this source.
Usage: ``ppe_source: {type: density, relaxation: 1.0}``.
"""
from __future__ import annotations

from numba import njit, prange
from pydantic import Field

from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class DensityParams(StageParams):
    relaxation: float = Field(1.0, gt=0, le=1, description="factor on the source (1)")


@njit(cache=True, parallel=True)
def density_source(n, n0, rho, dt, relaxation, out):
    c = -relaxation * rho / (dt * dt)
    for i in prange(n.shape[0]):
        out[i] = c * (n[i] - n0) / n0


@register
class Density(Stage):
    kind = "ppe_source"
    name = "density"
    Params = DensityParams
    reads = ("n",)
    writes = ("source",)

    def build(self, ctx: BuildContext):
        n0, rho, relax = ctx.n0, ctx.rho, self.params.relaxation

        def fill(state, nbrs, dt):
            density_source(state["n"], n0, rho, dt, relax, state["source"])

        return fill

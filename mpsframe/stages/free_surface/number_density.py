"""Classic free-surface test on the number density — eq. (14): surface if n* < beta n0.

Usage: ``free_surface: {type: number_density, beta: 0.97}`` (the paper quotes 0.98).
"""
from __future__ import annotations

from numba import njit, prange
from pydantic import Field

from mpsframe.core.fields import DUMMY
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class NumberDensityParams(StageParams):
    beta: float = Field(0.97, gt=0, lt=1, description="surface if n* < beta*n0 (1)")


@njit(cache=True, parallel=True)
def classify_by_number_density(n, ptype, limit, surface):
    for i in prange(n.shape[0]):
        surface[i] = ptype[i] != DUMMY and n[i] < limit


@register
class NumberDensity(Stage):
    kind = "free_surface"
    name = "number_density"
    Params = NumberDensityParams
    reads = ("n", "type")
    writes = ("surface",)

    def build(self, ctx: BuildContext):
        limit = self.params.beta * ctx.n0

        def detect(state, nbrs):
            classify_by_number_density(state["n"], state["type"], limit, state["surface"])

        return detect

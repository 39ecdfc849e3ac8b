"""Manning bed friction spread over the water column (see :mod:`mpsframe.core.bed_friction`).

The resistance law of shallow-water dam-break models (the CADAM and Soares-Frazão
cases quote Manning's n for their flumes), applied to every fluid particle with the
local depth of its column.  Needs gravity along the last axis (the plan is the other
axes).  Usage: ``friction: {type: manning, n: 0.0125}``.
"""
from __future__ import annotations

from pydantic import Field

from mpsframe.config.models import downward_g
from mpsframe.core.bed_friction import apply_manning_friction, column_depths
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class ManningParams(StageParams):
    n: float = Field(gt=0, le=0.1, description="Manning coefficient, s m^-1/3")
    column_cell: float = Field(1.0, ge=0.5, le=10, description="plan cell width of the column depth, in l0 (1)")


@register
class Manning(Stage):
    kind = "friction"
    name = "manning"
    Params = ManningParams
    reads = ("x", "v", "type")
    writes = ("v", "column_depth")

    def scene_problem(self, config) -> str | None:
        if downward_g(config.physics.gravity) is None:
            return ("needs gravity along the last axis, pointing down "
                    f"(physics.gravity is {[float(c) for c in config.physics.gravity]})")
        return None

    def build(self, ctx: BuildContext):
        n, l0, gm = self.params.n, ctx.l0, downward_g(ctx.gravity)
        cell = self.params.column_cell * l0

        def rub(state, nbrs, dt):
            column_depths(state["x"], state["type"], l0, cell, state["column_depth"])
            apply_manning_friction(state["v"], state["type"], state["column_depth"], n, gm, l0, dt)

        return rub

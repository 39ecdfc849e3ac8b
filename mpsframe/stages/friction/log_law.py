"""Wall friction from the turbulent log law (see :mod:`mpsframe.core.wall_friction`).

The wall roughness is an equivalent sand roughness ``roughness`` (m; 0 = hydraulically
smooth: glass, perspex), or a Manning coefficient ``manning`` (s m^-1/3) converted by
Strickler's relation n = ks^(1/6) / 26.  Without it the walls of the model are
free-slip apart from the molecular viscosity of eq. (8), which at l0 of millimetres to
centimetres is negligible, and a dam-break front runs ahead of the measured one.
Usage: ``friction: {type: log_law, manning: 0.0125}`` or ``{type: log_law, roughness: 0.0}``.
"""
from __future__ import annotations

from pydantic import Field, model_validator

from mpsframe.core.wall_friction import apply_wall_friction
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register

STRICKLER = 26.0  # n = ks^(1/6) / 26


class LogLawParams(StageParams):
    roughness: float | None = Field(None, ge=0, description="equivalent sand roughness ks, m (0 = smooth)")
    manning: float | None = Field(None, gt=0, le=0.1, description="Manning coefficient n, s m^-1/3 (instead of roughness)")

    @model_validator(mode="after")
    def _one_of(self):
        if self.roughness is not None and self.manning is not None:
            raise ValueError("give either 'roughness' or 'manning', not both")
        return self

    def sand_roughness(self) -> float:
        """ks (m)."""
        if self.manning is not None:
            return (STRICKLER * self.manning) ** 6
        return self.roughness or 0.0


@register
class LogLaw(Stage):
    kind = "friction"
    name = "log_law"
    Params = LogLawParams
    reads = ("x", "v", "type", "normal", "depth")
    writes = ("v",)

    def build(self, ctx: BuildContext):
        ks = self.params.sand_roughness()
        l0, nu = ctx.l0, ctx.nu

        def rub(state, nbrs, dt):
            apply_wall_friction(state["x"], state["v"], state["type"], state["normal"], state["depth"],
                                nbrs.start, nbrs.index, l0, ks, nu, dt)

        return rub

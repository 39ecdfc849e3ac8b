"""Pairwise collision of approaching particles closer than ``distance`` * l0
(Koshizuka et al.'s MPS collision model); see :mod:`mpsframe.core.collision`.

The default collision stage: without it, pairs that come closer than about 0.6 l0
produce pressure spikes (the 1/r^2 of eqs. 4 and 13) that eject particles through
walls in the dam-break tests.  Usage: ``collision: {type: pairwise, distance: 0.5,
restitution: 0.2}``; ``walls: false`` skips wall neighbours, ``wall_normal: true`` makes
a wall collision that of a smooth wall (along its normal; no brake along the bed).
"""
from __future__ import annotations

from pydantic import Field

from mpsframe.core.collision import collision_velocity_change
from mpsframe.core.integrate import correct
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class PairwiseParams(StageParams):
    distance: float = Field(0.5, gt=0, le=1, description="collision distance as a fraction of l0 (1)")
    restitution: float = Field(0.2, ge=0, le=1, description="coefficient of restitution (1)")
    walls: bool = Field(True, description="also collide with wall particles (infinitely heavy)")
    wall_normal: bool = Field(False, description="a wall collision acts along the wall's surface normal "
                              "(a smooth wall), not along the line between the particles")


@register
class Pairwise(Stage):
    kind = "collision"
    name = "pairwise"
    Params = PairwiseParams
    reads = ("x", "v", "type", "normal")
    writes = ("dv",)

    def build(self, ctx: BuildContext):
        dist = self.params.distance * ctx.l0
        e = self.params.restitution
        walls = self.params.walls
        wall_normal = self.params.wall_normal

        def collide(state, nbrs, dt):
            collision_velocity_change(state["x"], state["v"], state["type"], state["normal"], nbrs.start, nbrs.index, dist, e, walls,
                                       wall_normal, state["dv"])
            correct(state["x"], state["v"], state["type"], state["dv"], dt)

        return collide

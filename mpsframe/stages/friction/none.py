"""No wall friction: walls are free-slip for the flow beyond molecular viscosity, as in
the paper.  The slot is empty and no phase is assembled for it.

Usage: ``friction: {type: none}`` (the default).
"""
from __future__ import annotations

from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class NoFriction(Stage):
    kind = "friction"
    name = "none"

    def build(self, ctx: BuildContext):
        return None

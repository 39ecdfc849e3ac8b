"""No particle shifting: the slot is empty and no phase is assembled for it.

Usage: ``shifting: {type: none}`` (the default; the paper does not shift).
"""
from __future__ import annotations

from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class NoShifting(Stage):
    kind = "shifting"
    name = "none"

    def build(self, ctx: BuildContext):
        return None

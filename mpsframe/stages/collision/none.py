"""No collision model: the slot is empty and no phase is assembled for it.

Usage: ``collision: {type: none}`` (the paper's choice; the default is ``pairwise``).
"""
from __future__ import annotations

from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class NoCollision(Stage):
    kind = "collision"
    name = "none"

    def build(self, ctx: BuildContext):
        return None

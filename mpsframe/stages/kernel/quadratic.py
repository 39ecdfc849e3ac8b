"""Smooth polynomial kernel W(r) = (1 - r/re)^2 for r < re.

Bounded, monotone, with zero slope at re (no force jump when a neighbour leaves the
support).  Usage: ``kernel: {type: quadratic}``.
"""
from __future__ import annotations

from mpsframe.core.kernels import quadratic_weight
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class Quadratic(Stage):
    kind = "kernel"
    name = "quadratic"

    def build(self, ctx: BuildContext):
        return quadratic_weight

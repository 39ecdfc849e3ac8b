"""Smooth polynomial kernel W(r) = (1 - r/re)^2 for r < re.

Bounded, monotone, with zero slope at re (no force jump when a neighbour leaves the
support).  Usage: ``kernel: {type: quadratic}``.
"""
from __future__ import annotations

from numba import njit

from mpsframe.core.signatures import KERNEL_SIGNATURE
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(KERNEL_SIGNATURE, cache=True)
def quadratic_weight(r, re):
    if r >= re:
        return 0.0
    q = 1.0 - r / re
    return q * q


@register
class Quadratic(Stage):
    kind = "kernel"
    name = "quadratic"

    def build(self, ctx: BuildContext):
        return quadratic_weight

"""Classic MPS kernel of Koshizuka & Oka (1996): W(r) = re/r - 1 for r < re.

Singular at r = 0; pairs closer than 0.01 re are evaluated at 0.01 re, so coincident
particles give a large but finite weight.  Usage: ``kernel: {type: koshizuka}``.
"""
from __future__ import annotations

from numba import njit

from mpsframe.core.signatures import KERNEL_SIGNATURE
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@njit(KERNEL_SIGNATURE, cache=True)
def koshizuka_weight(r, re):
    if r >= re:
        return 0.0
    rr = r if r > 1e-2 * re else 1e-2 * re
    return re / rr - 1.0


@register
class Koshizuka(Stage):
    kind = "kernel"
    name = "koshizuka"

    def build(self, ctx: BuildContext):
        return koshizuka_weight

"""Classic MPS kernel of Koshizuka & Oka (1996): W(r) = re/r - 1 for r < re.

Singular at r = 0; pairs closer than 0.01 re are evaluated at 0.01 re, so coincident
particles give a large but finite weight.  Usage: ``kernel: {type: koshizuka}``.
"""
from __future__ import annotations

from mpsframe.core.kernels import koshizuka_weight
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class Koshizuka(Stage):
    kind = "kernel"
    name = "koshizuka"

    def build(self, ctx: BuildContext):
        return koshizuka_weight

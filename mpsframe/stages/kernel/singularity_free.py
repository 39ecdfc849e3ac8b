"""Singularity-free kernel of MLParticle-SJTU — SPEC / paper eq. (3).

    W(r) = re / (0.85 r + 0.15 re) - 1   for r < re,  0 otherwise

Finite at r = 0 (W(0) = 1/0.15 - 1), which keeps close pairs from producing huge
pressure forces.  Usage: ``kernel: {type: singularity_free}``.
"""
from __future__ import annotations

from mpsframe.core.kernels import singularity_free_weight
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


@register
class SingularityFree(Stage):
    kind = "kernel"
    name = "singularity_free"

    def build(self, ctx: BuildContext):
        return singularity_free_weight

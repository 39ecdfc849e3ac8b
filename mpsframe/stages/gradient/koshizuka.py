"""Pressure gradient of Koshizuka & Oka (1996):

    <grad P>_i = D/n0 sum_j (P_j - P_min,i)/|r_ij|^2 (r_j - r_i) W(r_ij)

with P_min,i the lowest pressure among i and its neighbours; only repulsive, which
stabilises but does not conserve momentum.  Walls enter with the
wall model's pressure (:mod:`mpsframe.core.boundary`).
Usage: ``gradient: {type: koshizuka}``.
"""
from __future__ import annotations

from mpsframe.core.pressure_gradient import MINUS_LOWEST
from mpsframe.stages.gradient.conservative import Conservative
from mpsframe.stages.registry import register


@register
class KoshizukaGradient(Conservative):
    """Pressure gradient of Koshizuka & Oka (1996): eq. (4)'s sum with P_j - P_min,i in place of P_i + P_j."""

    name = "koshizuka"
    pair_pressure = MINUS_LOWEST

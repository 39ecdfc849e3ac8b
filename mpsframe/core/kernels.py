"""The built-in MPS kernels W(r, re) (dimensionless; r, re in m) and their dispatch.

Operators take a kernel as two arguments: its id (one of the constants below, or
``PLUGIN`` for any other) and its compiled function (first-class, see
:mod:`mpsframe.core.signatures`).  :func:`kernel_weight` calls a built-in directly, so
numba inlines it, and falls back to the indirect call for a plugin's kernel — on the 3D
number density that indirect call made the pair loop 1.3x slower.
"""
from __future__ import annotations

from numba import njit

from mpsframe.core.signatures import KERNEL_SIGNATURE

PLUGIN = -1
SINGULARITY_FREE = 0
KOSHIZUKA = 1
QUADRATIC = 2


@njit(KERNEL_SIGNATURE, cache=True)
def singularity_free_weight(r, re):
    """W = re / (0.85 r + 0.15 re) - 1 for r < re — SPEC / paper eq. (3); W(0) is finite."""
    if r >= re:
        return 0.0
    return re / (0.85 * r + 0.15 * re) - 1.0


@njit(KERNEL_SIGNATURE, cache=True)
def koshizuka_weight(r, re):
    """W = re / r - 1 for r < re (Koshizuka & Oka 1996), r clamped at 0.01 re."""
    if r >= re:
        return 0.0
    rr = r if r > 1e-2 * re else 1e-2 * re
    return re / rr - 1.0


@njit(KERNEL_SIGNATURE, cache=True)
def quadratic_weight(r, re):
    """W = (1 - r/re)^2 for r < re: bounded, zero slope at re."""
    if r >= re:
        return 0.0
    q = 1.0 - r / re
    return q * q


@njit(cache=True, inline="always")
def kernel_weight(kind, weight, r, re):
    """W(r, re) of the kernel ``kind``; ``weight`` is called only for ``PLUGIN``."""
    if kind == SINGULARITY_FREE:
        return singularity_free_weight(r, re)
    if kind == KOSHIZUKA:
        return koshizuka_weight(r, re)
    if kind == QUADRATIC:
        return quadratic_weight(r, re)
    return weight(r, re)


def kernel_id_of(weight) -> int:
    """The id :func:`kernel_weight` knows ``weight`` by (``PLUGIN`` unless a built-in)."""
    built_in = {singularity_free_weight: SINGULARITY_FREE, koshizuka_weight: KOSHIZUKA, quadratic_weight: QUADRATIC}
    return built_in.get(weight, PLUGIN)

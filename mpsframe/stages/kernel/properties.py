"""What makes a weight function an MPS kernel (SPEC eq. 3 and its kin): finite and
non-negative on 0 < r < re, non-increasing in r, positive near r = 0, and zero at re and
beyond.  The built-in kernels are tested for these (tests/stages/test_stage_kernels.py); a
plugin's kernel is checked with them before a run (assembly/resolve.py), since n0,
lambda and every operator assume them."""
from __future__ import annotations

import math
from typing import Callable

SAMPLES = 400  # radii sampled on (0, re)


def compiled_problem(weight: Callable[[float, float], float]) -> str | None:
    """Why ``weight`` cannot be handed to the numba core (it is not an @njit function), or
    None when it can: the operators take the weight as a compiled argument."""
    from numba.core.dispatcher import Dispatcher

    if isinstance(weight, Dispatcher):
        return None
    return (f"built {type(weight).__name__} {getattr(weight, '__name__', '')!s}, not a numba function: a kernel's "
            "build returns its weight compiled with @njit(KERNEL_SIGNATURE) (mpsframe.core.signatures), which "
            "the numba operators call; see plugins/wendland_kernel.py")


def weight_problem(weight: Callable[[float, float], float], re: float) -> str | None:
    """Why ``weight(r, re)`` (r, re in m) is not an MPS kernel, or None when it is."""
    radii = [re * (k + 1) / (SAMPLES + 1) for k in range(SAMPLES)]
    values = [float(weight(r, re)) for r in radii]
    for r, w in zip(radii, values):
        if not math.isfinite(w) or w < 0:
            return f"gives W({r / re:.3g} re) = {w:g}, where a weight is finite and non-negative"
    if values[0] <= 0:
        return f"gives W({radii[0] / re:.3g} re) = {values[0]:g}, where a weight is positive near r = 0"
    scale = max(values)
    for (r0, w0), (r1, w1) in zip(zip(radii, values), zip(radii[1:], values[1:])):
        if w1 > w0 + 1e-12 * scale:
            return (f"rises from W({r0 / re:.3g} re) = {w0:g} to W({r1 / re:.3g} re) = {w1:g}, where a weight "
                    "does not increase with r")
    for f in (1.0, 1.0 + 1e-9, 1.5, 4.0):
        w = float(weight(f * re, re))
        if w != 0.0:
            return f"gives W({f:g} re) = {w:g}, where a weight vanishes at re and beyond"
    return None

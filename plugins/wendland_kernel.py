"""Wendland C2 kernel for mpsframe — a worked example of a third-party stage.

    W(r) = (1 - r/re)^4 (1 + 4 r/re)   for r < re,  0 otherwise

Wendland (1995), Adv. Comput. Math. 4:389-396, eq. (4.6) with the support re (unnormalised:
MPS only uses ratios such as n / n0, so the constant factor cancels).  Smooth (C2) at
re, bounded (W(0) = 1), monotone decreasing.

Usage in a scene file::

    plugins: [path/to/wendland_kernel.py]      # relative to the scene file
    numerics:
      stages:
        kernel: {type: wendland}

The file registers its stage at import, through the same registry as the built-ins;
``mpsframe stages kernel --plugin plugins/wendland_kernel.py`` lists it.
"""
from __future__ import annotations

from numba import njit

from mpsframe.core.signatures import KERNEL_SIGNATURE
from mpsframe.stages.base import BuildContext, Stage
from mpsframe.stages.registry import register


# The explicit signature float64(float64, float64) is what the core's operators take as
# their weight argument (a first-class function type), so any kernel fits them.
# cache=True works: mpsframe.registry.load_plugin_file imports the file under a module name
# that is stable across processes, which numba's on-disk cache needs to reload it.
@njit(KERNEL_SIGNATURE, cache=True)
def wendland_weight(r, re):
    """W(r, re) of the Wendland C2 kernel (dimensionless); r and re in m."""
    if r >= re:
        return 0.0
    q = r / re
    a = 1.0 - q
    return a * a * a * a * (1.0 + 4.0 * q)


@register
class Wendland(Stage):
    """Wendland C2 weight (1 - r/re)^4 (1 + 4 r/re); no parameters."""

    kind = "kernel"
    name = "wendland"

    def build(self, ctx: BuildContext):
        return wendland_weight

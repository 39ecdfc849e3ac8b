"""Water depth at plan positions from the fluid particles (SPEC §4).

Estimator: the fluid volume per unit plan area under a smooth window,

    h(g) = l0^D * sum_fluid  prod_d  hat(x_d - g_d; w) ,   hat(s; w) = max(0, 1 - |s|/w) / w

over the D-1 horizontal coordinates.  On a resting lattice with w a multiple of l0 the
hats form a partition of unity, so h is exact; a splashing particle adds at most
l0^D / w^(D-1) (a fraction of a layer), so h never jumps by whole layers.  Counting
fluid only makes h the depth above the local bed.
"""
from __future__ import annotations

from numba import njit

from mpsframe.core.fields import FLUID


@njit(cache=True)
def measure_depths(x, ptype, gauge_xy, half_width, l0, out):
    """Fill ``out[g]`` (m) for each gauge plan position ``gauge_xy[g]`` (m)."""
    dim = x.shape[1]
    vol = l0**dim
    for g in range(gauge_xy.shape[0]):
        out[g] = 0.0
    for i in range(x.shape[0]):
        if ptype[i] != FLUID:
            continue
        for g in range(gauge_xy.shape[0]):
            w = vol
            for d in range(dim - 1):
                s = abs(x[i, d] - gauge_xy[g, d])
                if s >= half_width:
                    w = 0.0
                    break
                w *= (1.0 - s / half_width) / half_width
            out[g] += w

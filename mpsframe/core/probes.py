"""Pressure at fixed points (a wall's pressure sensor) from the fluid particles.

A probe at point x_s (m) reads the hat-weighted mean, over the fluid particles within
its radius R, of each particle's pressure carried hydrostatically to the probe,

    p_s = sum_i w_i max(0, P_i + rho g.(x_s - x_i)) / sum_i w_i ,   w_i = max(0, 1 - |x_s - x_i|/R) ,

and 0 Pa (air) where no fluid is within R.  The hydrostatic carry removes the bias of
the nearest fluid standing half a spacing off a wall and above or below the sensor: in
water at rest it gives rho g (depth of x_s) whatever the particles' offsets.  A particle
carried above its own free surface stands for air, hence the max(0, .).  Neither SPEC nor
the paper defines a probe: this is mpsframe's output (the paper's pressure is the PPE's,
eq. 13; the wall model, mpsframe/core/boundary.py, extrapolates it in the same way).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from mpsframe.core.fields import FLUID


@njit(cache=True)
def measure_pressures(x, p, ptype, points, radius, rho, g, out):
    """Fill ``out[s]`` (Pa) for each probe point ``points[s]`` (m, D values) from the
    particles' positions ``x`` (m), pressures ``p`` (Pa) and types, with probe radius
    ``radius`` (m), density ``rho`` (kg/m^3) and gravity ``g`` (m/s^2, D values)."""
    n_probes = points.shape[0]
    dim = x.shape[1]
    weight = np.zeros(n_probes)
    for s in range(n_probes):
        out[s] = 0.0
    for i in range(x.shape[0]):
        if ptype[i] != FLUID:
            continue
        for s in range(n_probes):
            r2 = 0.0
            head = 0.0
            for d in range(dim):
                dx = points[s, d] - x[i, d]
                r2 += dx * dx
                head += g[d] * dx
            if r2 >= radius * radius:
                continue
            w = 1.0 - math.sqrt(r2) / radius
            carried = p[i] + rho * head
            out[s] += w * (carried if carried > 0.0 else 0.0)
            weight[s] += w
    for s in range(n_probes):
        if weight[s] > 0.0:
            out[s] /= weight[s]

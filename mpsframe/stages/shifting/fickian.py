"""Fickian particle shifting (after Xu et al. 2009 and Lind et al. 2012), in MPS form.

After each step every fluid particle moves by

    dr_i = coefficient * l0 * F_i / |F|0 ,   |dr_i| <= max_shift * l0,

where F_i is the neighbour-asymmetry vector of eq. (15) (it points from the crowded
side towards the sparse one) and |F|0 its value on a flat free surface.  Two or more layers inside a regular
lattice F = 0 and nothing moves (the layer under a resting free surface creeps outward
by about 6e-4 l0 per step at the defaults); where particles cluster or open gaps the shift restores an even
spacing, which removes the particle-scale noise that otherwise grows in the pressure
projection (clustering, the zig-zag sliding of neighbouring columns).  Free-surface
particles move only along the surface (the component along F is removed), so the
surface itself does not diffuse.  Velocities are not changed.
Usage: ``shifting: {type: fickian, coefficient: 0.02, max_shift: 0.05}``.
"""
from __future__ import annotations

import math

from numba import njit, prange
from pydantic import Field

from mpsframe.core.fields import FLUID
from mpsframe.core.lattice import surface_asymmetry0
from mpsframe.core.operators import compute_asymmetry
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class FickianParams(StageParams):
    coefficient: float = Field(0.02, gt=0, le=1, description="shift per step per unit of |F|/|F|0, in l0 (1)")
    max_shift: float = Field(0.05, gt=0, le=0.5, description="largest shift per step, in l0 (1)")


@njit(cache=True, parallel=True)
def shift_particles(x, f, ptype, surface, scale, limit):
    dim = x.shape[1]
    for i in prange(x.shape[0]):
        if ptype[i] != FLUID:
            continue
        norm = 0.0
        for d in range(dim):
            norm += f[i, d] * f[i, d]
        norm = math.sqrt(norm)
        if norm == 0.0 or surface[i]:
            continue  # a surface particle's F is the surface normal: no tangential part
        mag = scale * norm
        if mag > limit:
            mag = limit
        for d in range(dim):
            x[i, d] += mag * f[i, d] / norm


@register
class Fickian(Stage):
    kind = "shifting"
    name = "fickian"
    Params = FickianParams
    reads = ("x", "type", "surface")
    writes = ("x", "asymmetry")

    def build(self, ctx: BuildContext):
        f0 = surface_asymmetry0(ctx.dim, ctx.l0, ctx.re_n, ctx.kernel, ctx.n0)
        scale = self.params.coefficient * ctx.l0 / f0
        limit = self.params.max_shift * ctx.l0
        kernel_id = ctx.kernel_id
        weight, re, coef = ctx.kernel, ctx.re_n, ctx.dim / ctx.n0

        def shift(state, nbrs, dt):
            compute_asymmetry(state["x"], nbrs.start, nbrs.index, kernel_id, weight, re, coef, state["asymmetry"])
            shift_particles(state["x"], state["asymmetry"], state["type"], state["surface"], scale, limit)

        return shift

"""Free-surface detection by neighbour asymmetry (MLParticle-SJTU) — eqs. (15)-(16).

A particle is on the surface if n* < ``n_low`` n0; interior if n* >= ``n_high`` n0;
in between, on the surface if |F| > ``alpha`` |F|0, where F is the asymmetry vector
of eq. (15) and |F|0 its value for a particle on the flat surface of the initial
lattice.  Usage: ``free_surface: {type: asymmetry, alpha: 0.9}``.
"""
from __future__ import annotations

import math

from numba import njit, prange
from pydantic import Field, model_validator

from mpsframe.core.fields import DUMMY
from mpsframe.core.lattice import surface_asymmetry0
from mpsframe.core.operators import compute_asymmetry
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class AsymmetryParams(StageParams):
    alpha: float = Field(0.9, gt=0, description="threshold on |F| as a fraction of |F|0 (1)")
    n_low: float = Field(0.8, gt=0, lt=1, description="below n_low*n0 a particle is surface (1)")
    n_high: float = Field(0.97, gt=0, le=1, description="at or above n_high*n0 a particle is interior (1)")

    @model_validator(mode="after")
    def _band(self):
        if self.n_low >= self.n_high:
            raise ValueError(f"n_low ({self.n_low}) must be below n_high ({self.n_high})")
        return self


@njit(cache=True, parallel=True)
def classify_by_asymmetry(n, f, ptype, n0, n_low, n_high, f_limit, surface):
    for i in prange(n.shape[0]):
        if ptype[i] == DUMMY:
            surface[i] = False
        elif n[i] < n_low * n0:
            surface[i] = True
        elif n[i] >= n_high * n0:
            surface[i] = False
        else:
            s = 0.0
            for d in range(f.shape[1]):
                s += f[i, d] * f[i, d]
            surface[i] = math.sqrt(s) > f_limit


@register
class Asymmetry(Stage):
    kind = "free_surface"
    name = "asymmetry"
    Params = AsymmetryParams
    reads = ("x", "n", "type")
    writes = ("asymmetry", "surface")

    def build(self, ctx: BuildContext):
        p = self.params
        f0 = surface_asymmetry0(ctx.dim, ctx.l0, ctx.re_n, ctx.kernel, ctx.n0)
        f_limit = p.alpha * f0
        coef = ctx.dim / ctx.n0
        kernel_id = ctx.kernel_id
        weight, re, n0 = ctx.kernel, ctx.re_n, ctx.n0

        def detect(state, nbrs):
            compute_asymmetry(state["x"], nbrs.start, nbrs.index, kernel_id, weight, re, coef, state["asymmetry"])
            classify_by_asymmetry(state["n"], state["asymmetry"], state["type"], n0, p.n_low, p.n_high, f_limit, state["surface"])

        return detect

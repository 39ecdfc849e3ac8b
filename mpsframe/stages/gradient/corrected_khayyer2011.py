"""First-order-consistent pressure gradient with the corrective matrix of
Khayyer & Gotoh (2011):

    <grad P>_i = C_i . D/n0 sum_j (P_j - Pref_i)/|r_ij|^2 (r_j - r_i) W(r_ij),
    C_i = [ D/n0 sum_j (r_j - r_i) (x) (r_j - r_i) / |r_ij|^2 W(r_ij) ]^-1

``Pref_i`` is P_i itself (``reference: self``) or the neighbourhood minimum
(``reference: min``, Koshizuka's stabilising choice).  With ``self`` the matrix C_i makes
the gradient of any linear field exact even where the neighbourhood is one-sided — on
the free surface and next to walls — where the uncorrected forms give surface
particles only about half of the support they need against gravity.  With ``min`` the
extra term (P_i - Pmin_i) C_i sum r_ij/r^2 W adds a repulsion where the neighbourhood is
one-sided; it vanishes in the interior and where P_i is the minimum (a surface
particle).  ``min_dynamic`` (mpsframe's variant) takes the exact ``self`` gradient and
adds Koshizuka's repulsion driven by the *dynamic* pressure Pd = P - rho g.r only,

    + D/n0 (Pd_i - min_j Pd_j) sum_j (r_j - r_i)/|r_ij|^2 W(r_ij),

which still separates particles that cluster, while a fluid at rest (Pd uniform) feels
none of it: with ``min`` the hydrostatic pressure difference across the stencil turns any
shear of the particle lattice into a growing shear force.  Where det(C_i^-1) <
``min_determinant``^(D/2) (a nearly isolated particle)
the correction falls back to the identity.  Walls enter with the wall model's pressure;
walls whose extrapolated pressure is not positive (above the free surface) are left out.
Usage: ``gradient: {type: corrected, reference: min}``.
"""
from __future__ import annotations

import math
from typing import Literal

from numba import prange
from numba.types import int64, void
from pydantic import Field

from mpsframe.core.boundary import lowest_pressure_seen, pressure_seen
from mpsframe.core.fields import FLUID
from mpsframe.core.operators import coordinate
from mpsframe.core.kernels import kernel_weight
from mpsframe.core.moments import ZERO_MOMENT, add_outer_product, solve_moment_system
from mpsframe.core.signatures import F1, F2, F8, I1, I32, I64, KIND, WEIGHT, njit_on_first_call
from mpsframe.stages.base import BuildContext, Stage, StageParams
from mpsframe.stages.registry import register


class CorrectedParams(StageParams):
    reference: Literal["min", "self", "min_dynamic"] = Field(
        "min", description="pressure subtracted from P_j: neighbourhood minimum, P_i, or P_i plus a repulsion by the dynamic pressure"
    )
    min_determinant: float = Field(0.05, ge=0, description="use no correction where det of the normalised moment matrix is below this^(D/2) (1)")


@njit_on_first_call(void(F2, F2, F1, I1, F2, I64, I32, KIND, WEIGHT, F8, F8, F8, F1, F8, int64, F8, F2), cache=True, parallel=True)
def corrected_gradient(x, v, p, ptype, normal, nbr_start, nbr_index, kind, weight, re, coef, rho, g, dt, mode, min_det, out):
    re2 = re * re
    dim = x.shape[1]
    gx = g[0]
    gy = g[1]
    gz = g[2] if dim == 3 else 0.0
    for i in prange(x.shape[0]):
        for d in range(dim):
            out[i, d] = 0.0
        if ptype[i] != FLUID:
            continue
        pref = lowest_pressure_seen(x, v, p, ptype, normal, i, nbr_start, nbr_index, re2, rho, g, dt) if mode == 1 else p[i]
        xi = x[i, 0]
        yi = x[i, 1]
        zi = coordinate(x, i, 2)
        # mode 2: dynamic pressure Pd = P - rho g.r (constant in a fluid at rest)
        pd_i = p[i] - rho * (gx * xi + gy * yi + gz * zi)
        pd_min = pd_i
        ax = ay = az = 0.0  # sum r_ij W / r^2
        sx = sy = sz = 0.0  # sum (P_j - Pref) r_ij W / r^2
        mom = ZERO_MOMENT  # sum r_ij (x) r_ij W / r^2
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_index[k]
            dx = x[j, 0] - xi
            dy = x[j, 1] - yi
            dz = coordinate(x, j, 2) - zi
            r2 = dx * dx + dy * dy + dz * dz
            if r2 < re2 and r2 > 0.0:
                pj = pressure_seen(x, v, p, ptype, normal, i, j, rho, g, dt)
                if ptype[j] != FLUID and pj <= 0.0:
                    continue  # a wall facing air above the free surface
                w = kernel_weight(kind, weight, math.sqrt(r2), re) / r2
                c = (pj - pref) * w
                if mode == 2:
                    pd_j = pj - rho * (gx * x[j, 0] + gy * x[j, 1] + gz * coordinate(x, j, 2))
                    ax += dx * w
                    ay += dy * w
                    az += dz * w
                    if pd_j < pd_min:
                        pd_min = pd_j
                sx += c * dx
                sy += c * dy
                sz += c * dz
                mom = add_outer_product(mom, w, dx, dy, dz)
        qx, qy, qz, _ = solve_moment_system(dim, mom, coef, coef * sx, coef * sy, coef * sz, min_det)
        out[i, 0] = qx
        out[i, 1] = qy
        if dim == 3:
            out[i, 2] = qz
        if mode == 2:
            # Koshizuka's repulsion, driven by the dynamic pressure only: it still
            # separates clustering particles but a fluid at rest feels none of it
            rep = coef * (pd_i - pd_min)
            out[i, 0] += rep * ax
            out[i, 1] += rep * ay
            if dim == 3:
                out[i, 2] += rep * az


@register
class Corrected(Stage):
    kind = "gradient"
    name = "corrected"
    Params = CorrectedParams
    reads = ("x", "v", "p", "type", "normal")
    writes = ("grad_p",)

    def build(self, ctx: BuildContext):
        kernel_id = ctx.kernel_id
        weight, re, coef = ctx.kernel, ctx.re_grad, ctx.dim / ctx.n0_grad
        rho, g = ctx.rho, ctx.gravity
        mode = {"self": 0, "min": 1, "min_dynamic": 2}[self.params.reference]
        min_det = self.params.min_determinant ** (ctx.dim / 2)

        def gradient(state, nbrs, dt):
            corrected_gradient(state["x"], state["v"], state["p"], state["type"], state["normal"], nbrs.start, nbrs.index, kernel_id, weight, re, coef, rho, g, dt, mode, min_det, state["grad_p"])

        return gradient

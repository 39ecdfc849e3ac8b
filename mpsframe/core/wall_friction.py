"""Turbulent wall shear stress on the fluid layer next to a solid surface (log law).

At the distance y (m) of the first fluid layer from the wall, the tangential speed u
(m/s) and the friction velocity u_tau (m/s) obey the log law of a wall with
equivalent sand roughness ks (m), blended with the smooth-wall law
(Christoffersen & Jonsson 1985):

    u / u_tau = (1/kappa) ln(y / y0),   y0 = ks/30 + nu / (9 u_tau),   kappa = 0.41,

which gives u+ = 2.44 ln(y+) + 5.4 for a smooth wall and 2.44 ln(30 y / ks) for a
rough one.  Where that has no solution (the viscous sublayer, y+ below about 11)
the laminar stress u_tau^2 = nu u / y is used.  The stress rho u_tau^2 acts on the
particle's face towards the wall (l0^(D-1)), so its acceleration is u_tau^2 / l0,
applied implicitly to the tangential velocity: u <- u / (1 + dt u_tau^2 / (u l0)).
"""
from __future__ import annotations

import math

from numba import njit, prange

from mpsframe.core.boundary import nearest_surface, wall_patch_radius

KAPPA = 0.41


@njit(cache=True)
def friction_velocity(u, y, ks, nu):
    """u_tau (m/s) for tangential speed u (m/s) at distance y (m) from the wall."""
    if u <= 0.0:
        return 0.0
    laminar = math.sqrt(nu * u / y)
    ut = max(laminar, 0.03 * u)
    for _ in range(30):
        y0 = ks / 30.0 + nu / (9.0 * ut)
        if y <= 1.2 * y0:  # inside the roughness / viscous sublayer
            return laminar
        new = KAPPA * u / math.log(y / y0)
        if abs(new - ut) <= 1e-10 * u:
            ut = new
            break
        ut = new
    return max(ut, laminar)


@njit(cache=True, parallel=True)
def apply_wall_friction(x, v, ptype, normal, depth, nbr_start, nbr_index, l0, ks, nu, dt):
    """Slow the tangential velocity of fluid particles within l0 of a solid surface.

    The nearest surface is :func:`mpsframe.core.boundary.nearest_surface`, as for the
    wall clearance.
    """
    dim = x.shape[1]
    y = 0.5 * l0  # centre of the first lattice layer
    reach2 = (2.0 * l0) ** 2
    patch = wall_patch_radius(l0, dim)
    for i in prange(x.shape[0]):
        if ptype[i] != 0:
            continue
        d, jw = nearest_surface(x, ptype, normal, depth, nbr_start, nbr_index, i, reach2, patch)
        if jw < 0 or d >= l0:
            continue
        vn = 0.0
        for a in range(dim):
            vn += v[i, a] * normal[jw, a]
        ut2 = 0.0
        for a in range(dim):
            c = v[i, a] - vn * normal[jw, a]
            ut2 += c * c
        u = math.sqrt(ut2)
        if u == 0.0:
            continue
        tau = friction_velocity(u, y, ks, nu)
        factor = 1.0 / (1.0 + dt * tau * tau / (u * l0))
        for a in range(dim):
            c = v[i, a] - vn * normal[jw, a]
            v[i, a] = vn * normal[jw, a] + factor * c

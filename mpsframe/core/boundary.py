"""Wall boundary model: wall particles carry no pressure unknown; the pressure a fluid
particle i sees at a wall particle j is extrapolated from P_i (a Neumann condition):

    P_j = P_i + b_ij,
    b_ij = rho g.r_ij - rho (g.n)(r_ij.n) + (rho/dt) min(V*_i.n, 0) (r_ij.n)

with r_ij = r_j - r_i and n the wall's unit normal (out of the solid).  The first two
terms are the hydrostatic variation along the wall; the last sets the normal pressure
gradient that removes the velocity V*_i carries into the wall in one step
(dP/dn = rho/dt V*.n, the projection's wall condition), and never pulls fluid onto a
wall.  For fluid at rest on a wall, V* = g dt and b_ij = rho g.r_ij: hydrostatic.
This is the "equivalent wall model" that SPEC §1 allows in place of wall layers in
the PPE; it needs wall layers out to the largest influence radius.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def wall_pressure_offset(x, v, normal, i, j, rho, g, dt):
    dim = x.shape[1]
    g_r = 0.0
    g_n = 0.0
    r_n = 0.0
    v_n = 0.0
    for d in range(dim):
        r = x[j, d] - x[i, d]
        g_r += g[d] * r
        g_n += g[d] * normal[j, d]
        r_n += r * normal[j, d]
        v_n += v[i, d] * normal[j, d]
    approach = v_n
    if approach > 0.0:
        approach = 0.0
    return rho * (g_r - g_n * r_n) + rho / dt * approach * r_n


@njit(cache=True, inline="always")
def pressure_seen(x, v, p, ptype, normal, i, j, rho, g, dt):
    """Pressure of neighbour j as seen by fluid particle i (Pa): its own for fluid,
    the extrapolated P_i + b_ij for walls, never below 0 (a wall above the free
    surface faces air, not suction)."""
    if ptype[j] == 0:
        return p[j]
    pw = p[i] + wall_pressure_offset(x, v, normal, i, j, rho, g, dt)
    return pw if pw > 0.0 else 0.0

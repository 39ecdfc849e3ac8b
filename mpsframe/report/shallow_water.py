"""A one-dimensional shallow-water reference for a 2D scene: the de Saint-Venant model that
the flume's source papers use, so the particle solution's gauges can be set beside it.

    h_t + (h u)_x = 0
    (h u)_t + (h u^2 + g h^2 / 2)_x = -g h z_x - g n^2 |u| u / h^(1/3)

with h the depth (m), u the depth-averaged velocity (m/s), z the bed (m) and n Manning's
coefficient (s m^-1/3).  Finite volumes, first order in space and time: the HLL flux on
the hydrostatic reconstruction of Audusse et al. (2004, SIAM J. Sci. Comput.
25:2050-2065), which keeps a lake at rest over any bed at rest and depths non-negative;
reflecting walls at both ends; the friction term applied implicitly, as the particle
model's Manning stage does (mpsframe/core/bed_friction.py).  It knows nothing of
vertical accelerations, so it answers for a wave's travel, not for splash or a plunging
overflow.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DRY_M = 1e-6  # depth below which a cell holds no momentum, m


@dataclass
class ChannelProfile:
    """Cell centres x (m), bed z (m) and initial depth h (m) of a channel at rest."""

    x: np.ndarray
    bed: np.ndarray
    depth: np.ndarray

    @property
    def dx(self) -> float:
        return float(self.x[1] - self.x[0])


def profile_from_config(cfg, dx: float) -> ChannelProfile:
    """The channel of a 2D scene: between the walls of its tank (or its domain), its bed
    the highest of its bed profiles (flat beyond their ends, as in the particle scene),
    filled from its fluid boxes at rest (a box's water stands at its top wherever the
    bed is below).  Refuses scenes it cannot read as a channel."""
    scene = cfg.scene
    if scene.dimension != 2:
        raise ValueError("the shallow-water reference reads 2D scenes only")
    tanks = [s for s in scene.solids if s.type == "tank"]
    beds = [s for s in scene.solids if s.type == "bed_profile"]
    others = [s.type for s in scene.solids if s.type not in ("tank", "bed_profile")]
    if others:
        raise ValueError(f"scene.solids: a {others[0]!r} solid is not a channel bed")
    lo = tanks[0].min if tanks else scene.domain.min
    hi = tanks[0].max if tanks else scene.domain.max
    n_cells = max(int(round((hi[0] - lo[0]) / dx)), 2)
    x = lo[0] + (np.arange(n_cells) + 0.5) * (hi[0] - lo[0]) / n_cells
    bed = np.full(n_cells, float(lo[1]))
    for b in beds:
        px, pz = np.array(b.points, float).T
        bed = np.maximum(bed, np.interp(x, px, pz))
    depth = np.zeros(n_cells)
    for block in scene.fluid:
        if getattr(block, "velocity", None):
            raise ValueError("scene.fluid: a block with an initial velocity is not at rest")
        inside = (x >= block.min[0]) & (x <= block.max[0]) & (bed >= block.min[1] - 1e-12)
        depth = np.where(inside, np.maximum(depth, block.max[1] - bed), depth)
    return ChannelProfile(x=x, bed=bed, depth=np.maximum(depth, 0.0))


def _hll_step(h, q, bed, g, dx, cfl):
    """Advance (h, q = h u) by one stable step; returns (h, q, dt).  Ghost cells mirror the
    end cells with the velocity reversed (walls)."""
    hg = np.concatenate(([h[0]], h, [h[-1]]))
    qg = np.concatenate(([-q[0]], q, [-q[-1]]))
    zg = np.concatenate(([bed[0]], bed, [bed[-1]]))
    u = np.where(hg > DRY_M, qg / np.maximum(hg, DRY_M), 0.0)
    speed = np.max(np.abs(u) + np.sqrt(g * hg))
    dt = cfl * dx / max(speed, 1e-9)
    hl, hr, ul, ur, zl, zr = hg[:-1], hg[1:], u[:-1], u[1:], zg[:-1], zg[1:]
    zf = np.maximum(zl, zr)  # hydrostatic reconstruction at each face (Audusse et al. 2004)
    hls = np.maximum(0.0, hl + zl - zf)
    hrs = np.maximum(0.0, hr + zr - zf)
    cl, cr = np.sqrt(g * hls), np.sqrt(g * hrs)
    sl = np.minimum(ul - cl, ur - cr)
    sr = np.maximum(ul + cl, ur + cr)
    fl_h, fr_h = hls * ul, hrs * ur
    fl_q, fr_q = hls * ul * ul + 0.5 * g * hls * hls, hrs * ur * ur + 0.5 * g * hrs * hrs
    span = np.maximum(sr - sl, 1e-12)
    f_h = np.where(sl >= 0, fl_h, np.where(sr <= 0, fr_h, (sr * fl_h - sl * fr_h + sl * sr * (hrs - hls)) / span))
    f_q = np.where(sl >= 0, fl_q, np.where(sr <= 0, fr_q,
                                            (sr * fl_q - sl * fr_q + sl * sr * (hrs * ur - hls * ul)) / span))
    # the bed slope enters as the pressure difference between a cell's own depth and its
    # reconstructed depth at each face
    src_left_face = 0.5 * g * (hr * hr - hrs * hrs)[:-1]   # cell k, its left face
    src_right_face = 0.5 * g * (hl * hl - hls * hls)[1:]   # cell k, its right face
    h = h - dt / dx * (f_h[1:] - f_h[:-1])
    q = q - dt / dx * (f_q[1:] + src_right_face - f_q[:-1] - src_left_face)
    h = np.maximum(h, 0.0)
    q = np.where(h > DRY_M, q, 0.0)
    return h, q, dt


def simulate(profile: ChannelProfile, g: float, manning: float, t_end: float,
             gauges_x: list[float], sample_s: float = 0.01, cfl: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """Depth (m) at each gauge position every ``sample_s`` up to ``t_end`` (s): returns
    (t [k], h [k, gauges]).  ``g`` (m/s^2) > 0; ``manning`` = 0 for a frictionless bed."""
    h = profile.depth.astype(float).copy()
    q = np.zeros_like(h)
    left_wall = profile.x[0] - 0.5 * profile.dx
    cells = [min(max(int((gx - left_wall) / profile.dx), 0), h.size - 1) for gx in gauges_x]
    times = np.arange(0.0, t_end + 0.5 * sample_s, sample_s)
    out = np.empty((times.size, len(cells)))
    out[0] = h[cells]
    t, k = 0.0, 1
    k_fric = g * manning * manning
    while k < times.size:
        h, q, dt = _hll_step(h, q, profile.bed, g, profile.dx, cfl)
        if k_fric > 0.0:
            hh = np.maximum(h, DRY_M)
            q = q / (1.0 + dt * k_fric * np.abs(q / hh) / hh ** (4.0 / 3.0))
        t += dt
        while k < times.size and times[k] <= t:
            out[k] = h[cells]
            k += 1
    return times, out

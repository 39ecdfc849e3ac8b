"""A shallow-water reference for a scene: the depth-averaged (de Saint-Venant) model that
the flumes' source papers use, over the scene's own plan — 1D along x for a 2D scene,
2D in (x, y) for a 3D one — so the particle solution's gauges can be set beside it.

    h_t + div(h u) = 0
    (h u)_t + div(h u u + g h^2 / 2 I) = -g h grad z - g n^2 |u| u / h^(1/3)

with h the depth (m), u the depth-averaged velocity (m/s), z the bed (m) and n Manning's
coefficient (s m^-1/3).  For a channel (a 2D scene) of a given flume width b the
friction may act on the hydraulic radius R = b h / (b + 2 h) in place of h, so that
the side walls' share of the wetted perimeter brakes the flow too:
-g n^2 |u| u h / R^(4/3) (the cross-section-averaged Saint-Venant friction slope).
Finite volumes on a uniform grid, first order in space and
time, fluxes in x and y from the same state: HLL on the hydrostatic reconstruction of
Audusse et al. (2004, SIAM J. Sci. Comput. 25:2050-2065), which keeps a lake at rest
over any bed at rest and depths non-negative; the tangential momentum upwinded with the
mass flux; friction applied implicitly, as the particle model's Manning stage does
(mpsframe/core/bed_friction.py).  Columns that are solid to the top of the domain are
walls (reflecting faces); open columns just outside a ``remove_outside`` domain drain,
as the particle scene removes what leaves.  An inflow (``scene.inflows``) is a source
in the open cells just downstream of its face: each step it adds the volume Q dt and
the momentum Q u_in dt there (u_in = Q over the area the water enters through, along
the face's normal), and the cells behind the face, where the particle model's buffer
stands, are walls.  The model knows nothing of vertical accelerations: it answers for
a wave's travel, not for splash or a plunging overflow.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from mpsframe.config.models import downward_g
from mpsframe.geometry.sdf import scene_distance

DRY_M = 1e-6  # depth below which a cell holds no momentum, m


@dataclass(frozen=True)
class InflowSource:
    """Water fed into the cells ``cells`` (index arrays, as ``PlanGrid.cell_of``), each
    taking its share ``weights`` (summing to 1): ``rate(t)`` m^3/s (m^2/s in a channel)
    entering along the unit plan ``normal`` through a face of ``area_of(rate, standing)``
    m^2 (m in a channel), ``standing`` the depth (m) of the water in those cells, and
    ``depth`` m (which bounds the time step while the cells are still dry)."""

    cells: tuple[np.ndarray, np.ndarray]
    weights: np.ndarray
    rate: Callable[[float], float]
    area_of: Callable[[float, float], float]
    normal: tuple[float, float]
    depth: float

    def speed(self, t: float, h: np.ndarray | None = None) -> float:
        """Speed (m/s) of the water through the face at time ``t`` (s), into the depths
        ``h`` (m, the grid's; dry if not given)."""
        rate = self.rate(t)
        standing = 0.0 if h is None else float(np.sum(h[self.cells] * self.weights))
        return rate / self.area_of(rate, standing)


@dataclass
class PlanGrid:
    """Cell centres along each plan axis (m), the bed z (m) and initial depth h (m) of
    every cell (shape (nx, ny); ny = 1 for a channel), which cells are walls, which
    drain (water there leaves the scene), and the inflows that feed it."""

    axes: tuple[np.ndarray, ...]
    bed: np.ndarray
    depth: np.ndarray
    wall: np.ndarray
    drain: np.ndarray
    inflows: tuple[InflowSource, ...] = field(default=())

    @property
    def spacing(self) -> tuple[float, ...]:
        return tuple(float(a[1] - a[0]) for a in self.axes)

    def cell_of(self, position) -> tuple[int, int]:
        idx = []
        for a, d, p in zip(self.axes, self.spacing, position):
            idx.append(min(max(int((p - (a[0] - 0.5 * d)) / d), 0), a.size - 1))
        return (idx[0], idx[1] if len(idx) > 1 else 0)


def channel(x: np.ndarray, bed: np.ndarray, depth: np.ndarray) -> PlanGrid:
    """A 1D channel between walls from its cell centres x, bed and depth (m)."""
    shape = (x.size, 1)
    return PlanGrid(axes=(np.asarray(x, float),), bed=np.reshape(bed, shape).astype(float),
                    depth=np.reshape(depth, shape).astype(float), wall=np.zeros(shape, bool),
                    drain=np.zeros(shape, bool))


def grid_from_scene(scene, gravity, dx: float, inflow_areas=None) -> PlanGrid:
    """The plan of a scene (a validated ``scene:`` section) on cells of width ``dx`` (m),
    one ring of cells beyond its domain: the bed of each column is the lowest point above
    the solids (to 1e-6 m), a column solid to the domain's top is a wall, and the fluid
    boxes stand at their tops wherever the bed is below.  ``gravity`` (m/s^2) must point
    down the last axis.  ``inflow_areas``: per inflow, the face area (m^2, m in a
    channel) its water entered through in the particle run as a function of the rate
    and the depth (m) standing downstream (``InflowBuffer.area_into``,
    report/inflow_faces.py); by default the face's geometric extent."""
    if downward_g(gravity) is None:
        raise ValueError("needs gravity along the last axis, pointing down "
                         f"(physics.gravity is {[float(c) for c in gravity]})")
    lo, hi = np.asarray(scene.domain.min, float), np.asarray(scene.domain.max, float)
    plan = scene.dimension - 1
    axes = []
    for d in range(plan):
        n = max(int(round((hi[d] - lo[d]) / dx)), 2)
        step = (hi[d] - lo[d]) / n
        axes.append(lo[d] + (np.arange(-1, n + 1) + 0.5) * step)
    mesh = np.meshgrid(*axes, indexing="ij")
    cols = np.stack([m.ravel() for m in mesh], axis=1)
    shape = mesh[0].shape if plan == 2 else (axes[0].size, 1)
    z_lo, z_hi = lo[-1], hi[-1]

    def open_at(z):
        return scene_distance(scene.solids, np.column_stack([cols, z])) > 0.0

    # a column is a wall if it is solid just below the domain's top; otherwise its bed is
    # where solid gives way to open (one crossing: the scenes have no overhangs)
    above = np.full(cols.shape[0], z_hi - 1e-3 * (z_hi - z_lo))
    wall = ~open_at(above)
    below = np.full(cols.shape[0], z_lo)
    while np.max(above - below) > 1e-6:  # m
        mid = 0.5 * (below + above)
        o = open_at(mid)
        above, below = np.where(o, mid, above), np.where(o, below, mid)
    bed = np.where(wall, z_hi, above)
    depth = np.zeros(cols.shape[0])
    for block in scene.fluid:
        if block.velocity is not None and np.any(block.velocity):
            raise ValueError("scene.fluid: a block with an initial velocity is not at rest")
        inside = np.all((cols >= np.asarray(block.min[:plan])) & (cols <= np.asarray(block.max[:plan])), axis=1)
        inside &= ~wall & (bed >= block.min[-1] - 1e-9)
        depth = np.where(inside, np.maximum(depth, block.max[-1] - bed), depth)
    outside = np.any((cols < lo[:plan]) | (cols > hi[:plan]), axis=1)
    drain = outside & ~wall & bool(scene.domain.remove_outside)
    wall |= outside & ~drain
    r = lambda a: a.reshape(shape)  # noqa: E731
    sources = []
    for k, f in enumerate(scene.inflows):
        behind, cells, weights = _inflow_cells(f, cols, axes, wall | drain, plan)
        wall |= behind
        extent = float(np.prod(np.subtract(f.max, f.min)))  # m^2 (m in a channel)
        area_of = (lambda rate, standing, a=extent: a) if inflow_areas is None else inflow_areas[k]
        normal = [0.0, 0.0]
        normal[f.axis] = f.sign
        sources.append(InflowSource(tuple(np.unravel_index(cells, shape)), weights,
                                    lambda t, f=f, a=area_of(0.0, 0.0): f.rate_at(t, a), area_of, tuple(normal),
                                    float(f.max[-1] - f.min[-1])))
    depth[wall | drain] = 0.0
    return PlanGrid(axes=tuple(axes), bed=r(bed), depth=r(np.maximum(depth, 0.0)), wall=r(wall), drain=r(drain),
                    inflows=tuple(sources))


def _inflow_cells(f, cols, axes, closed, plan):
    """(cells behind the face within its extent, flat indices of the first open cells
    downstream of it, each one's share of the face) for the inflow ``f``."""
    s = f.sign * (cols[:, f.axis] - f.at)
    within = np.ones(cols.shape[0], bool)
    share = np.ones(cols.shape[0])
    if plan == 2:  # across the face: the cells' overlap with [min, max] of the other plan axis
        other = 1 - f.axis
        d = axes[other][1] - axes[other][0]
        lo, hi = f.min[0], f.max[0]
        overlap = np.clip(np.minimum(cols[:, other] + 0.5 * d, hi) - np.maximum(cols[:, other] - 0.5 * d, lo), 0.0, None)
        within, share = overlap > 0.0, overlap
    step = axes[f.axis][1] - axes[f.axis][0]
    first = within & ~closed & (s > 0.0) & (s <= step)
    weights = share[first] / share[first].sum() if first.any() else share[first]
    return within & (s < 0.0), np.flatnonzero(first), weights


def _face_fluxes(h, un, ut, z, wall, g, axis):
    """HLL fluxes (mass, normal and tangential momentum) through the faces between
    neighbours along ``axis``, and the hydrostatic-reconstruction terms of the cells on
    each side.  A wall neighbour is the mirror of its open neighbour."""
    take = lambda a, s: np.take(a, np.arange(s, a.shape[axis] - 1 + s), axis=axis)  # noqa: E731
    hl, hr, ul, ur, tl, tr, zl, zr = (take(a, s) for a in (h, un, ut, z) for s in (0, 1))
    wl, wr = take(wall, 0), take(wall, 1)
    hl, ul, tl, zl = np.where(wl, hr, hl), np.where(wl, -ur, ul), np.where(wl, tr, tl), np.where(wl, zr, zl)
    hr, ur, tr, zr = np.where(wr, hl, hr), np.where(wr, -ul, ur), np.where(wr, tl, tr), np.where(wr, zl, zr)
    zf = np.maximum(zl, zr)
    hls, hrs = np.maximum(0.0, hl + zl - zf), np.maximum(0.0, hr + zr - zf)
    cl, cr = np.sqrt(g * hls), np.sqrt(g * hrs)
    sl, sr = np.minimum(ul - cl, ur - cr), np.maximum(ul + cl, ur + cr)
    span = np.maximum(sr - sl, 1e-12)

    def hll(fl, fr, ql, qr):
        return np.where(sl >= 0, fl, np.where(sr <= 0, fr, (sr * fl - sl * fr + sl * sr * (qr - ql)) / span))

    f_h = hll(hls * ul, hrs * ur, hls, hrs)
    f_n = hll(hls * ul * ul + 0.5 * g * hls * hls, hrs * ur * ur + 0.5 * g * hrs * hrs, hls * ul, hrs * ur)
    f_t = f_h * np.where(f_h >= 0, tl, tr)
    both = wl & wr
    f_h, f_n, f_t = (np.where(both, 0.0, f) for f in (f_h, f_n, f_t))
    # the cell's own depth against its reconstructed one: the bed's slope, face by face
    src_l = np.where(both, 0.0, 0.5 * g * (hl * hl - hls * hls))  # for the cell left of the face
    src_r = np.where(both, 0.0, 0.5 * g * (hr * hr - hrs * hrs))  # for the cell right of it
    return f_h, f_n, f_t, src_l, src_r


def _divergence(flux, axis, n):
    """Out minus in through each cell's two faces along ``axis``, for the n - 2 cells
    inside the ring of ``n`` (the faces' array has n - 1 entries along ``axis``)."""
    return np.take(flux, np.arange(1, n - 1), axis=axis) - np.take(flux, np.arange(0, n - 2), axis=axis)


def _step(h, qx, qy, grid, g, cfl, max_dt=np.inf):
    """One stable step of (h, qx, qy), at most ``max_dt`` (s); returns them and dt (s).
    The grid is wrapped in a ring of wall cells, so its edges reflect."""
    open_ = ~grid.wall
    u = np.where(h > DRY_M, qx / np.maximum(h, DRY_M), 0.0)
    v = np.where(h > DRY_M, qy / np.maximum(h, DRY_M), 0.0)
    c = np.sqrt(g * h)
    spacing = grid.spacing
    rate = np.max((np.abs(u) + c)[open_]) / spacing[0]
    if len(spacing) > 1:
        rate += np.max((np.abs(v) + c)[open_]) / spacing[1]
    dt = min(cfl / max(rate, 1e-9), max_dt)
    ring = lambda a, fill=0.0: np.pad(a, 1, constant_values=fill)  # noqa: E731
    hp, up, vp, zp, wp = ring(h), ring(u), ring(v), ring(grid.bed), ring(grid.wall, True)
    dh, dqx, dqy = np.zeros_like(h), np.zeros_like(h), np.zeros_like(h)
    for axis, (un, ut, dn, dtn) in enumerate([(up, vp, dqx, dqy), (vp, up, dqy, dqx)][:len(spacing)]):
        n = hp.shape[axis]
        f_h, f_n, f_t, src_l, src_r = _face_fluxes(hp, un, ut, zp, wp, g, axis)
        across = [slice(1, -1), slice(1, -1)]
        across[axis] = slice(None)
        across = tuple(across)  # the ring's cells beside the grid carry no faces along axis
        k = dt / spacing[axis]
        dh -= k * _divergence(f_h[across], axis, n)
        dtn -= k * _divergence(f_t[across], axis, n)
        # normal momentum: flux plus the reconstruction term on each side of each face
        right_face = np.take(src_l[across], np.arange(1, n - 1), axis=axis)
        left_face = np.take(src_r[across], np.arange(0, n - 2), axis=axis)
        dn -= k * (_divergence(f_n[across], axis, n) + right_face - left_face)
    h = np.where(open_, np.maximum(h + dh, 0.0), 0.0)
    wet = h > DRY_M
    qx = np.where(wet & open_, qx + dqx, 0.0)
    qy = np.where(wet & open_, qy + dqy, 0.0) if len(spacing) > 1 else qy
    drain = grid.drain
    h, qx, qy = np.where(drain, 0.0, h), np.where(drain, 0.0, qx), np.where(drain, 0.0, qy)
    return h, qx, qy, dt


@dataclass(frozen=True)
class SectionSamples:
    """A cross-section as the grid sees it: plan points (M, 2) m along it, the length (m;
    1 for a channel's section, per unit width) each stands for, and the unit plan normal."""

    points: np.ndarray
    weights: np.ndarray
    normal: tuple[float, float]


def section_samples(grid: PlanGrid, origin, normal, length: float) -> SectionSamples:
    """The samples of a section from ``origin`` (plan m), unit plan ``normal`` and plan
    ``length`` (m; its direction is the normal turned a quarter turn anticlockwise, as in
    mpsframe/core/sections.py): one point per unit width in a channel, else points every
    half a cell along the segment, each standing for its share of the length."""
    if len(grid.axes) == 1:
        return SectionSamples(np.array([[float(origin[0]), 0.0]]), np.ones(1), (float(normal[0]), 0.0))
    n = max(1, int(np.ceil(2.0 * length / min(grid.spacing))))
    along = (np.arange(n) + 0.5) / n * length
    direction = np.array([-normal[1], normal[0]], float)
    points = np.asarray(origin, float)[None, :] + along[:, None] * direction[None, :]
    return SectionSamples(points, np.full(n, length / n), (float(normal[0]), float(normal[1])))


def simulate(grid: PlanGrid, g: float, manning: float, t_end: float, gauges: list,
             sample_s: float = 0.01, cfl: float = 0.4,
             width_m: float | None = None, velocity: bool = False,
             sections: list[SectionSamples] | None = None) -> tuple[np.ndarray, ...]:
    """Depth (m) at each gauge's plan position every ``sample_s`` up to ``t_end`` (s):
    returns (t [k], h [k, gauges]), with ``velocity`` also the depth-averaged
    velocity (m/s; nan in a dry cell) uv [k, gauges, 2] along x and y, and with
    ``sections`` (:func:`section_samples`) last the discharge through each, q [k, sections]
    (m^2/s per unit width in a channel, m^3/s in a plan).  ``g`` (m/s^2) > 0;
    ``manning`` 0 for a smooth bed; ``width_m``: the flume's width b (m) for friction on
    the hydraulic radius (module docstring), None for a wide channel (R = h)."""
    if width_m is not None and width_m <= 0.0:
        raise ValueError(f"width_m must be > 0 (got {width_m})")
    h = grid.depth.astype(float).copy()
    qx, qy = np.zeros_like(h), np.zeros_like(h)
    cells = tuple(np.array(ix) for ix in zip(*[grid.cell_of(np.atleast_1d(p)) for p in gauges]))
    times = np.arange(0.0, t_end + 0.5 * sample_s, sample_s)
    out = np.empty((times.size, len(gauges)))
    uv = np.full((times.size, len(gauges), 2), np.nan)
    sections = sections or []
    section_cells = [tuple(np.array(ix) for ix in zip(*[grid.cell_of(p[:len(grid.axes)]) for p in s.points]))
                     for s in sections]
    q_out = np.zeros((times.size, len(sections)))

    def sample(k):
        if gauges:
            out[k] = h[cells]
        for j, (s, c) in enumerate(zip(sections, section_cells)):
            q_out[k, j] = float(np.sum((qx[c] * s.normal[0] + qy[c] * s.normal[1]) * s.weights))
        if velocity and gauges:
            wet = h[cells] > DRY_M
            uv[k, wet, 0] = qx[cells][wet] / h[cells][wet]
            uv[k, wet, 1] = qy[cells][wet] / h[cells][wet]

    sample(0)
    t, k = 0.0, 1
    k_fric = g * manning * manning
    cell_area = float(np.prod(grid.spacing))  # m^2, or m in a channel
    while k < times.size:
        # the water an inflow feeds moves at its speed plus the face's wave speed
        fed = max((src.speed(t) + np.sqrt(g * src.depth) for src in grid.inflows), default=0.0)  # dry: the fastest
        h, qx, qy, dt = _step(h, qx, qy, grid, g, cfl, cfl * min(grid.spacing) / fed if fed > 0 else np.inf)
        for src in grid.inflows:  # the step's inflow, at its middle
            volume = src.rate(t + 0.5 * dt) * dt / cell_area * src.weights
            push = volume * src.speed(t + 0.5 * dt, h)
            h[src.cells] += volume
            qx[src.cells] += push * src.normal[0]
            if len(grid.axes) > 1:
                qy[src.cells] += push * src.normal[1]
        if k_fric > 0.0:
            hh = np.maximum(h, DRY_M)
            radius = hh if width_m is None else width_m * hh / (width_m + 2.0 * hh)
            speed = np.hypot(qx, qy) / hh
            factor = 1.0 / (1.0 + dt * k_fric * speed / radius ** (4.0 / 3.0))
            qx, qy = qx * factor, qy * factor
        t += dt
        while k < times.size and times[k] <= t:
            sample(k)
            k += 1
    result = (times, out, uv) if velocity else (times, out)
    return result + (q_out,) if sections else result

"""Fill a scene with particles on the cubic lattice of spacing l0.

Lattice points sit at (i + 1/2) l0 from the global origin, so a solid surface at a
multiple of l0 lies on a cell face: the first wall layer is l0/2 inside it and the
first fluid layer l0/2 outside, one l0 apart.  Each particle stands for one l0^D cell,
which makes particle counts equal to volume / l0^D.

Inside solids, points within ``wall_layers`` l0 of the surface become wall particles
and the next ``dummy_layers`` l0 dummy particles; deeper points are dropped.  A point
on a surface (a face through lattice centres) is a wall particle, whatever the
rounding of l0 (:func:`snap_ties`).  Each wall and dummy particle carries the unit
normal of the nearest solid surface (the gradient of the signed distance, pointing
out of the solid), which the wall boundary model needs.  Fluid fills the fluid boxes
outside every solid.  Walls may extend ``(wall_layers + dummy_layers) l0`` beyond the
domain.

A gate (``scene.gates``) is a box of wall and dummy layers of its own, built from its
own distance field where no fixed solid is; its particles carry the gate's number
(1, 2, ...) in ``gate`` so that the time step can move them.  An inflow
(``scene.inflows``) adds its buffer of wall layers behind its face
(:mod:`mpsframe.geometry.inflow`), after every other particle, numbered in ``inflow``;
no fluid is filled where a buffer stands.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mpsframe.config.models import BoxSolid, Scene
from mpsframe.geometry.inflow import InflowBuffer, build_inflow_buffers, inside_buffers, travelled_by
from mpsframe.geometry.sdf import box_distance, scene_distance

FLUID, WALL, DUMMY = 0, 1, 2
TIE = 1e-7  # in units of l0: a point this close to a face or a layer edge lies on it


@dataclass
class ParticleSet:
    x: np.ndarray  # (N, D) m
    v: np.ndarray  # (N, D) m/s
    type: np.ndarray  # (N,) int8
    normal: np.ndarray  # (N, D) unit outward normal of walls, 0 for fluid
    depth: np.ndarray  # (N,) depth of a wall particle below the solid surface (m), 0 for fluid
    gate: np.ndarray | None = None  # (N,) int16: 1 + index of the scene gate a wall particle is part of, else 0
    inflow: np.ndarray | None = None  # (N,) int16: 1 + index of the inflow whose buffer a particle is in, else 0
    inflows: list[InflowBuffer] = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        """Particles by type as built; an inflow's buffer is counted on its own."""
        fixed = self.type if self.inflow is None else np.where(self.inflow > 0, -1, self.type)
        out = {name: int((fixed == k).sum()) for k, name in ((FLUID, "fluid"), (WALL, "wall"), (DUMMY, "dummy"))}
        if self.inflow is not None:
            out["inflow_buffer"] = int((self.inflow > 0).sum())
        return out


def _axis_points(lo: float, hi: float, l0: float) -> np.ndarray:
    i0 = int(np.floor(lo / l0 - 0.5)) - 1
    i1 = int(np.ceil(hi / l0 - 0.5)) + 1
    c = (np.arange(i0, i1 + 1) + 0.5) * l0
    return c[(c >= lo - TIE * l0) & (c <= hi + TIE * l0)]


def block_layers(lo, hi, l0: float) -> list[int]:
    """Lattice layers of spacing ``l0`` (m) that a box [lo, hi) holds along each axis: the
    lattice centres (k + 1/2) l0 inside it (half-open, as :func:`build_particles` fills)."""
    return [len(c) for c in block_sites(lo, hi, l0)]


def block_sites(lo, hi, l0: float) -> list[np.ndarray]:
    """The lattice centres (k + 1/2) l0 (m) along each axis that a box [lo, hi) holds, as
    :func:`build_particles` fills it (whole layers)."""
    out = []
    for a, b in zip(lo, hi):
        c = _axis_points(a, b, l0)
        out.append(c[(c >= a - TIE * l0) & (c < b - TIE * l0)])
    return out


def any_site_outside_solids(solids, lo, hi, l0: float, sample: int = 20_000, chunk: int = 1_000_000) -> bool:
    """Whether a lattice site of the box [lo, hi) lies outside every solid, where
    :func:`build_particles` can put fluid.  A random sample of the box's sites first
    (fast for the millions of a reservoir); all of them, in chunks, only where no sampled
    site is outside."""
    axes = block_sites(lo, hi, l0)
    total = int(np.prod([len(a) for a in axes]))
    if total == 0:
        return False
    if not solids:
        return True
    rng = np.random.default_rng(0)
    picked = np.stack([a[rng.integers(0, len(a), min(sample, total))] for a in axes], axis=1)
    if np.any(snap_ties(scene_distance(solids, picked), l0) > 0):
        return True
    return any(np.any(snap_ties(scene_distance(solids, p), l0) > 0) for p in lattice_slabs(axes, chunk))


def lattice_slabs(axes: list[np.ndarray], chunk: int):
    """The points (M, D) of the grid ``axes`` (the coordinates along each axis, m), a slab
    of the first axis at a time of about ``chunk`` points: bounded memory for any grid."""
    rest = axes[1:]
    per_slab = int(np.prod([len(a) for a in rest])) if rest else 1
    step = max(1, chunk // max(per_slab, 1))
    for s in range(0, len(axes[0]), step):
        grids = np.meshgrid(axes[0][s:s + step], *rest, indexing="ij")
        yield np.stack([g.ravel() for g in grids], axis=1)


def top_layer(hi: float, l0: float) -> tuple[float, float]:
    """The lattice layer that a box's top ``hi`` (m) cuts, as (its centre in m, the part of
    it below ``hi``, 0 to 1): (0.15, 0.5) for a top at 0.15 m with l0 = 0.02 m, whose
    whole layers hold 0.14 m; (0.13, 0.75) for 0.135 m, whose whole layers, rounded to
    the nearest, hold 0.14 m; a part of 0 where ``hi`` lies on a layer's edge."""
    k = np.floor(hi / l0 - TIE)
    part = hi / l0 - k
    return float((k + 0.5) * l0), (0.0 if part >= 1.0 - TIE else float(part))


def layers_held(block, l0: float) -> list[float]:
    """How many layers of spacing ``l0`` (m) a fluid box fills along each axis, as
    :func:`build_particles` fills it before any solid is taken out: whole layers, and with
    ``fill: volume`` the layer its top cuts as the part of it below the top (7.5 for
    Case A's 0.15 m pool at l0 = 0.02 m).  Their product times l0^D is the volume held."""
    held = [float(n) for n in block_layers(block.min, block.max, l0)]
    centre, part = top_layer(block.max[-1], l0)
    if block.fill == "volume" and part > 0 and centre >= block.min[-1] - TIE * l0:
        held[-1] = block_layers(block.min[-1:], [centre - 0.5 * l0], l0)[0] + part
    return held


def window_sum_range(half_width_l0: float, samples: int = 400) -> tuple[float, float]:
    """The least and the most that the gauges' and sections' hats of half-width
    ``half_width_l0`` (in l0) sum to over the lattice columns of one axis, as the point
    moves between two columns: 1 and 1 for a whole number of l0 (a resting layer is read
    exactly), 0.889 and 1.111 for 1.5 l0 (README "Gauges")."""
    w = float(half_width_l0)
    columns = np.arange(-math.ceil(w) - 1, math.ceil(w) + 2)
    sums = [float(np.clip(1.0 - np.abs(x - columns) / w, 0.0, None).sum() / w) for x in np.arange(samples) / samples]
    return min(sums), max(sums)


# the offset of one row of an evenly filled layer from the next (3D): the golden ratio's
# fraction, so that the filled sites of neighbouring rows do not line up
_ROW_OFFSET = 0.6180339887498949


def evenly_filled(p: np.ndarray, l0: float, fraction: float) -> np.ndarray:
    """Which of the lattice points ``p`` (rows of one layer, m) to fill so that ``fraction``
    of them are, spread evenly: along x every site whose share floor(f (i + 1) + r) rises
    (a Bresenham line), each row y offset by r = j x 0.618 in 3D.  The choice depends only
    on a point's lattice index, not on which other points are asked."""
    i = np.round(p[:, 0] / l0 - 0.5)
    # + 1e-6: a fraction a rounding below 1/4 still fills every fourth site
    r = (np.round(p[:, 1] / l0 - 0.5) * _ROW_OFFSET if p.shape[1] == 3 else 0.0) + 1e-6
    return np.floor(fraction * (i + 1) + r) - np.floor(fraction * i + r) >= 1


def snap_ties(dist: np.ndarray, l0: float) -> np.ndarray:
    """Signed distances (m) within ``TIE`` l0 of a multiple of l0/2 set to that multiple.

    A face through lattice centres (y = 31.5 l0, say) puts points at distance 0, and a
    wall layer's lower edge at depth k l0; rounding in l0 or in the face coordinate
    would otherwise decide, point by point, on which side of the face they fall — the
    particle counts (and the flow) then hang on l0's last digits.
    """
    half = 0.5 * l0
    with np.errstate(invalid="ignore"):  # a scene without solids gives +inf everywhere
        nearest = np.round(dist / half) * half
        return np.where(np.abs(dist - nearest) < TIE * l0, nearest, dist)


def build_particles(
    scene: Scene, l0: float, wall_layers: int, dummy_layers: int, clearance: float = 0.0, chunk: int = 2_000_000,
    start_time: float = 0.0, gravity: float | None = None,
) -> ParticleSet:
    """Generate fluid, wall and dummy particles of ``scene`` at spacing ``l0`` (m); an
    inflow's buffer stands where it has moved to by ``start_time`` (s) (``gravity``, |g|
    in m/s^2, for an inflow with entry 'critical').

    Fluid lattice points closer than ``clearance`` (m) to a solid surface are left
    out — on a sloping bed the lattice puts some of them almost on the surface, where
    the wall clearance of the time step would push them out with a jolt.  Surfaces at
    multiples of l0 keep their first fluid layer (at l0/2) for any clearance <= l0/2.
    """
    d = scene.dimension
    margin = (wall_layers + dummy_layers) * l0
    lo = np.asarray(scene.domain.min, float) - margin
    hi = np.asarray(scene.domain.max, float) + margin
    axes = [_axis_points(lo[k], hi[k], l0) for k in range(d)]
    tie = TIE * l0
    xs, vs, ts, ds, gs = [], [], [], [], []
    layers = (wall_layers + dummy_layers) * l0
    dom_lo = np.asarray(scene.domain.min, float)
    dom_hi = np.asarray(scene.domain.max, float)
    buffers = build_inflow_buffers(scene, l0, wall_layers, dummy_layers, clearance, gravity)
    for p in lattice_slabs(axes, chunk):
        dist = snap_ties(scene_distance(scene.solids, p), l0)
        depth = -dist
        gate = np.zeros(p.shape[0], dtype=np.int16)
        if scene.gates:
            # a gate stands where no fixed solid is; fluid keeps clear of both
            gate_dist = np.stack([snap_ties(box_distance(p, g.min, g.max), l0) for g in scene.gates])
            nearest = np.argmin(gate_dist, axis=0)
            g_dist = gate_dist[nearest, np.arange(p.shape[0])]
            free = (dist > 0) & (g_dist <= 0)  # in a gate, outside every fixed solid
            in_gate = free & (-g_dist < layers)
            gate[in_gate] = nearest[in_gate] + 1
            depth = np.where(free, -g_dist, depth)
            dist = np.where(dist > 0, np.minimum(dist, g_dist), dist)
        wall = (dist <= 0) & (depth < wall_layers * l0)
        dummy = (dist <= 0) & (depth >= wall_layers * l0) & (depth < layers)
        fluid = np.zeros(p.shape[0], dtype=bool)
        vel = np.zeros_like(p)
        in_domain = np.all((p >= dom_lo - tie) & (p <= dom_hi + tie), axis=1)
        if buffers:
            in_domain &= ~inside_buffers(buffers, p)
        for block in scene.fluid:
            # half-open [min, max): a lattice centre on a block face belongs to one block only
            lo_b, hi_b = np.asarray(block.min), np.asarray(block.max)
            inside = np.all((p >= lo_b - tie) & (p < hi_b - tie), axis=1)
            if block.fill == "volume":  # the layer the top cuts, filled at the part of it below the top
                centre, part = top_layer(hi_b[-1], l0)
                if part > 0:
                    row = (np.all((p[:, :-1] >= lo_b[:-1] - tie) & (p[:, :-1] < hi_b[:-1] - tie), axis=1)
                           & (np.abs(p[:, -1] - centre) < tie) & (p[:, -1] >= lo_b[-1] - tie))
                    inside &= ~row
                    row[row] = evenly_filled(p[row], l0, part)
                    inside |= row
            inside &= (dist > 0) & (dist >= clearance - tie) & in_domain & ~fluid
            if block.velocity is not None:
                vel[inside] = np.asarray(block.velocity, float)
            fluid |= inside
        keep = fluid | wall | dummy
        t = np.full(p.shape[0], -1, dtype=np.int8)
        t[fluid] = FLUID
        t[wall] = WALL
        t[dummy] = DUMMY
        xs.append(p[keep])
        vs.append(vel[keep])
        ts.append(t[keep])
        ds.append(np.where(fluid, 0.0, depth)[keep])
        gs.append(gate[keep])
    x = np.concatenate(xs) if xs else np.zeros((0, d))
    v = np.concatenate(vs) if vs else np.zeros((0, d))
    ptype = np.concatenate(ts) if ts else np.zeros(0, np.int8)
    depth = np.concatenate(ds) if ds else np.zeros(0)
    gate = np.concatenate(gs) if gs else np.zeros(0, np.int16)
    order = np.argsort(ptype, kind="stable")  # fluid first, then walls, then dummies
    x, v, ptype, depth, gate = x[order], v[order], ptype[order], depth[order], gate[order]
    normal = np.zeros_like(x)
    solid = (ptype != FLUID) & (gate == 0)
    if solid.any():
        normal[solid] = surface_normals(scene.solids, x[solid], 0.25 * l0)
    for k, g in enumerate(scene.gates):
        own = gate == k + 1
        if own.any():
            normal[own] = surface_normals([BoxSolid(type="box", min=g.min, max=g.max)], x[own], 0.25 * l0)
    inflow = None
    if buffers:
        parts = [b.particles(travelled_by(f, b, start_time)) for f, b in zip(scene.inflows, buffers)]
        numbers = [np.full(len(px), b.number, np.int16) for b, (px, _, _) in zip(buffers, parts)]
        x = np.concatenate([x] + [px for px, _, _ in parts])
        ptype = np.concatenate([ptype] + [pt for _, pt, _ in parts])
        depth = np.concatenate([depth] + [pd for _, _, pd in parts])
        normal = np.concatenate([normal] + [np.tile(b.normal, (len(px), 1)) for b, (px, _, _) in zip(buffers, parts)])
        v = np.concatenate([v, np.zeros((len(x) - len(v), d))])
        inflow = np.concatenate([np.zeros(len(gate), np.int16)] + numbers)
        if scene.gates:
            gate = np.concatenate([gate, np.zeros(len(x) - len(gate), np.int16)])
    return ParticleSet(np.ascontiguousarray(x), np.ascontiguousarray(v), ptype, normal, depth,
                       gate if scene.gates else None, inflow, buffers)


def surface_normals(solids, p: np.ndarray, h: float) -> np.ndarray:
    """Unit gradient of the signed distance at points p (central differences of step h)."""
    grad = np.zeros_like(p)
    for k in range(p.shape[1]):
        e = np.zeros(p.shape[1])
        e[k] = h
        grad[:, k] = (scene_distance(solids, p + e) - scene_distance(solids, p - e)) / (2 * h)
    norm = np.linalg.norm(grad, axis=1, keepdims=True)
    return np.where(norm > 1e-12, grad / np.maximum(norm, 1e-12), 0.0)



def axis_aligned_faces(solid, dim: int, path: str) -> list[tuple[str, int, float, np.ndarray, np.ndarray]]:
    """``(path, axis, coordinate, lo, hi)`` of every axis-aligned plane face of ``solid``
    and its parts: box and tank bounds, an extrusion's end caps and its polygon's edges
    parallel to an axis, a bed profile's level stretches.  ``lo``/``hi`` (m, one entry per
    axis, +-inf where unbounded) bound the face's rectangle; along ``axis`` both are the
    coordinate."""
    inf = np.inf

    def face(axis, c, lo, hi):
        lo, hi = np.array(lo, float), np.array(hi, float)
        lo[axis] = hi[axis] = c
        return (path, axis, float(c), lo, hi)

    kind = solid.type
    if kind in ("box", "tank"):
        lo, hi = np.array(solid.min, float), np.array(solid.max, float)
        if kind == "tank":  # everything outside the interior, extended upwards: open top
            hi[dim - 1] = inf
        return [face(k, c, lo, hi) for k in range(dim) for c in (lo[k], hi[k]) if np.isfinite(c)]
    if kind == "extrusion":
        axis = "xyz".index(solid.axis)
        plane = [k for k in range(3) if k != axis]
        pts = np.asarray(solid.polygon, float)
        lo, hi = np.full(3, -inf), np.full(3, inf)
        lo[plane], hi[plane] = pts.min(axis=0), pts.max(axis=0)
        lo[axis], hi[axis] = solid.range
        out = [face(axis, c, lo, hi) for c in solid.range]
        for a, b in zip(pts, np.roll(pts, -1, axis=0)):
            for j in (0, 1):
                if a[j] == b[j] and a[1 - j] != b[1 - j]:
                    elo, ehi = lo.copy(), hi.copy()
                    elo[plane[1 - j]], ehi[plane[1 - j]] = min(a[1 - j], b[1 - j]), max(a[1 - j], b[1 - j])
                    out.append(face(plane[j], a[j], elo, ehi))
        return out
    if kind == "bed_profile":
        pts = solid.points
        out = [face(1, a[1], [a[0], -inf], [b[0], inf]) for a, b in zip(pts, pts[1:]) if a[1] == b[1]]
        out.append(face(1, pts[0][1], [-inf, -inf], [pts[0][0], inf]))  # flat beyond its ends
        out.append(face(1, pts[-1][1], [pts[-1][0], -inf], [inf, inf]))
        return out
    if kind == "union":
        return [f for k, p in enumerate(solid.parts) for f in axis_aligned_faces(p, dim, f"{path}.parts[{k}]")]
    if kind == "difference":
        out = axis_aligned_faces(solid.base, dim, f"{path}.base")
        return out + [f for k, p in enumerate(solid.subtract) for f in axis_aligned_faces(p, dim, f"{path}.subtract[{k}]")]
    return []


def face_on_lattice(scene, axis: int, c: float, lo: np.ndarray, hi: np.ndarray, l0: float, samples: int = 5) -> float | None:
    """Where the lattice puts a solid face (m along ``axis``): the midpoint between the last
    wall and the first fluid lattice centre across it, probed with the whole scene's solids
    at points of the face inside the domain.  ``None`` where no part of the face bounds the
    scene's solid inside the domain (buried in another solid, or outside)."""
    d = scene.dimension
    dom_lo, dom_hi = np.asarray(scene.domain.min, float), np.asarray(scene.domain.max, float)
    a, b = np.maximum(lo, dom_lo), np.minimum(hi, dom_hi)
    others = [k for k in range(d) if k != axis]
    if np.any(a[others] >= b[others]):
        return None
    frac = (np.arange(samples) + 0.5) / samples
    grids = np.meshgrid(*[a[k] + frac * (b[k] - a[k]) for k in others], indexing="ij")
    pts = np.zeros((grids[0].size, d))
    for k, g in zip(others, grids):
        pts[:, k] = g.ravel()
    centres = (np.arange(np.floor(c / l0) - 3, np.floor(c / l0) + 4) + 0.5) * l0  # along axis
    for p in pts:
        line = np.repeat(p[None, :], centres.size, axis=0)
        line[:, axis] = centres
        solid = scene_distance(scene.solids, line) <= 0
        inside = (centres >= dom_lo[axis]) & (centres <= dom_hi[axis])
        open_side = np.where(solid[:-1], inside[1:], inside[:-1])  # the non-solid centre of each pair
        mid = 0.5 * (centres[1:] + centres[:-1])
        change = np.flatnonzero((solid[1:] != solid[:-1]) & open_side & (np.abs(mid - c) <= 0.5 * l0 * (1 + 1e-9)))
        if change.size == 1:
            return float(mid[change[0]])
    return None

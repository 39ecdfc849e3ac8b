"""Fill a scene with particles on the cubic lattice of spacing l0.

Lattice points sit at (i + 1/2) l0 from the global origin, so a solid surface at a
multiple of l0 lies on a cell face: the first wall layer is l0/2 inside it and the
first fluid layer l0/2 outside, one l0 apart.  Each particle stands for one l0^D cell,
which makes particle counts equal to volume / l0^D.

Inside solids, points within ``wall_layers`` l0 of the surface become wall particles
and the next ``dummy_layers`` l0 dummy particles; deeper points are dropped.  Each
wall and dummy particle carries the unit normal of the nearest solid surface
(the gradient of the signed distance, pointing out of the solid), which the wall
boundary model needs.  Fluid fills the fluid boxes outside
every solid.  Walls may extend ``(wall_layers + dummy_layers) l0`` beyond the domain.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpsframe.config.models import Scene
from mpsframe.geometry.sdf import scene_distance

FLUID, WALL, DUMMY = 0, 1, 2


@dataclass
class ParticleSet:
    x: np.ndarray  # (N, D) m
    v: np.ndarray  # (N, D) m/s
    type: np.ndarray  # (N,) int8
    normal: np.ndarray  # (N, D) unit outward normal of walls, 0 for fluid
    depth: np.ndarray  # (N,) depth of a wall particle below the solid surface (m), 0 for fluid

    def counts(self) -> dict[str, int]:
        return {name: int((self.type == k).sum()) for k, name in ((FLUID, "fluid"), (WALL, "wall"), (DUMMY, "dummy"))}


def _axis_points(lo: float, hi: float, l0: float) -> np.ndarray:
    i0 = int(np.floor(lo / l0 - 0.5)) - 1
    i1 = int(np.ceil(hi / l0 - 0.5)) + 1
    c = (np.arange(i0, i1 + 1) + 0.5) * l0
    return c[(c >= lo - 1e-9 * l0) & (c <= hi + 1e-9 * l0)]


def block_layers(lo, hi, l0: float) -> list[int]:
    """Lattice layers of spacing ``l0`` (m) that a box [lo, hi) holds along each axis: the
    lattice centres (k + 1/2) l0 inside it (half-open, as :func:`build_particles` fills)."""
    out = []
    for a, b in zip(lo, hi):
        c = _axis_points(a, b, l0)
        out.append(int(np.count_nonzero((c >= a - 1e-9 * l0) & (c < b - 1e-9 * l0))))
    return out


def build_particles(
    scene: Scene, l0: float, wall_layers: int, dummy_layers: int, clearance: float = 0.0, chunk: int = 2_000_000
) -> ParticleSet:
    """Generate fluid, wall and dummy particles of ``scene`` at spacing ``l0`` (m).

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
    xs, vs, ts = [], [], []
    # iterate over slabs of the first axis to bound memory
    rest = [a for a in axes[1:]]
    per_slab = int(np.prod([len(a) for a in rest])) if rest else 1
    step = max(1, chunk // max(per_slab, 1))
    dom_lo = np.asarray(scene.domain.min, float)
    dom_hi = np.asarray(scene.domain.max, float)
    for s in range(0, len(axes[0]), step):
        grids = np.meshgrid(axes[0][s : s + step], *rest, indexing="ij")
        p = np.stack([g.ravel() for g in grids], axis=1)
        dist = scene_distance(scene.solids, p)
        depth = -dist
        wall = (dist <= 0) & (depth < wall_layers * l0)
        dummy = (dist <= 0) & (depth >= wall_layers * l0) & (depth < (wall_layers + dummy_layers) * l0)
        fluid = np.zeros(p.shape[0], dtype=bool)
        vel = np.zeros_like(p)
        in_domain = np.all((p >= dom_lo) & (p <= dom_hi), axis=1)
        for block in scene.fluid:
            # half-open [min, max): a lattice centre on a block face belongs to one block only
            tol = 1e-9 * l0
            inside = np.all((p >= np.asarray(block.min) - tol) & (p < np.asarray(block.max) - tol), axis=1)
            inside &= (dist > 0) & (dist >= clearance - 1e-9 * l0) & in_domain & ~fluid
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
    x = np.concatenate(xs) if xs else np.zeros((0, d))
    v = np.concatenate(vs) if vs else np.zeros((0, d))
    ptype = np.concatenate(ts) if ts else np.zeros(0, np.int8)
    order = np.argsort(ptype, kind="stable")  # fluid first, then walls, then dummies
    x, v, ptype = x[order], v[order], ptype[order]
    normal = np.zeros_like(x)
    depth = np.zeros(x.shape[0])
    solid = ptype != FLUID
    if solid.any():
        normal[solid] = surface_normals(scene.solids, x[solid], 0.25 * l0)
        depth[solid] = -scene_distance(scene.solids, x[solid])
    return ParticleSet(np.ascontiguousarray(x), np.ascontiguousarray(v), ptype, normal, depth)


def surface_normals(solids, p: np.ndarray, h: float) -> np.ndarray:
    """Unit gradient of the signed distance at points p (central differences of step h)."""
    grad = np.zeros_like(p)
    for k in range(p.shape[1]):
        e = np.zeros(p.shape[1])
        e[k] = h
        grad[:, k] = (scene_distance(solids, p + e) - scene_distance(solids, p - e)) / (2 * h)
    norm = np.linalg.norm(grad, axis=1, keepdims=True)
    return np.where(norm > 1e-12, grad / np.maximum(norm, 1e-12), 0.0)

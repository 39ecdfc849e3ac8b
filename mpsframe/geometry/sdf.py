"""Signed distance (m) of points to the solids of a scene: negative inside.

Exact for boxes, tanks, bed profiles and prisms; union is the minimum and difference
max(base, -subtract): both have the right sign everywhere and never overestimate the
depth inside (outside they may underestimate the distance) — enough to pick the wall
and dummy layers, which only need the sign and the depth below a surface.
Points are arrays of shape (M, D).
"""
from __future__ import annotations

from functools import singledispatch

import numpy as np

from mpsframe.config.models import (
    BedProfileSolid,
    BoxSolid,
    DifferenceSolid,
    ExtrusionSolid,
    TankSolid,
    UnionSolid,
)

_FAR = 1e6


def box_distance(p: np.ndarray, lo, hi) -> np.ndarray:
    """Signed distance (m) of points p (M, D) to the box [lo, hi].  Axis by axis, not as
    reductions over a short last axis: the same numbers, 3-4x faster on Case B's 10^6
    candidate sites (the largest part of building its particles)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    c = 0.5 * (lo + hi)
    h = 0.5 * (hi - lo)
    outside2 = np.zeros(p.shape[0])
    largest = np.full(p.shape[0], -np.inf)
    for d in range(p.shape[1]):
        q = np.abs(p[:, d] - c[d]) - h[d]
        np.maximum(largest, q, out=largest)
        np.maximum(q, 0.0, out=q)
        outside2 += q * q
    return np.sqrt(outside2) + np.minimum(largest, 0.0)


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (m) of 2D points p (M, 2) to the segment a-b."""
    ab = b - a
    t = np.clip(((p - a) @ ab) / float(ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def polyline_distance(p: np.ndarray, pts: np.ndarray) -> np.ndarray:
    d = np.full(p.shape[0], np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        d = np.minimum(d, segment_distance(p, a, b))
    return d


def polygon_distance(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance of 2D points to a closed polygon (negative inside, even-odd rule)."""
    closed = np.vstack([poly, poly[:1]])
    d = polyline_distance(p, closed)
    inside = np.zeros(p.shape[0], dtype=bool)
    for a, b in zip(closed[:-1], closed[1:]):
        crosses = (a[1] > p[:, 1]) != (b[1] > p[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = a[0] + (p[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        inside ^= crosses & (p[:, 0] < x_at)
    return np.where(inside, -d, d)


@singledispatch
def signed_distance(solid, p: np.ndarray) -> np.ndarray:
    raise TypeError(f"no signed distance for solid {type(solid).__name__}")


@signed_distance.register
def _(solid: BoxSolid, p):
    return box_distance(p, solid.min, solid.max)


@signed_distance.register
def _(solid: TankSolid, p):
    hi = list(solid.max)
    hi[-1] = _FAR  # the interior is open upwards
    return -box_distance(p, solid.min, hi)


@signed_distance.register
def _(solid: BedProfileSolid, p):
    pts = np.asarray(solid.points, float)
    ext = np.vstack([[pts[0, 0] - _FAR, pts[0, 1]], pts, [pts[-1, 0] + _FAR, pts[-1, 1]]])
    d = polyline_distance(p, ext)
    bed = np.interp(p[:, 0], ext[:, 0], ext[:, 1])
    return np.where(p[:, 1] < bed, -d, d)


_PLANE_AXES = {"z": (0, 1, 2), "y": (0, 2, 1), "x": (1, 2, 0)}


@signed_distance.register
def _(solid: ExtrusionSolid, p):
    a, b, w = _PLANE_AXES[solid.axis]
    d_plane = polygon_distance(p[:, [a, b]], np.asarray(solid.polygon, float))
    lo, hi = solid.range
    d_axis = np.abs(p[:, w] - 0.5 * (lo + hi)) - 0.5 * (hi - lo)
    outside = np.hypot(np.maximum(d_plane, 0.0), np.maximum(d_axis, 0.0))
    inside = np.minimum(np.maximum(d_plane, d_axis), 0.0)
    return outside + inside


@signed_distance.register
def _(solid: UnionSolid, p):
    return np.min([signed_distance(s, p) for s in solid.parts], axis=0)


@signed_distance.register
def _(solid: DifferenceSolid, p):
    d = signed_distance(solid.base, p)
    for s in solid.subtract:
        d = np.maximum(d, -signed_distance(s, p))
    return d


@singledispatch
def solid_bounds(solid, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (m) of a box that holds ``solid`` (±inf where it is
    unbounded: a tank's outside, a bed profile's flat ends and underside)."""
    raise TypeError(f"no bounds for solid {type(solid).__name__}")


@solid_bounds.register
def _(solid: BoxSolid, dim):
    return np.asarray(solid.min, float), np.asarray(solid.max, float)


@solid_bounds.register
def _(solid: TankSolid, dim):  # the walls around the tank's inside reach everywhere outside it
    return np.full(dim, -np.inf), np.full(dim, np.inf)


@solid_bounds.register
def _(solid: BedProfileSolid, dim):
    top = max(z for _, z in solid.points)
    return np.array([-np.inf, -np.inf]), np.array([np.inf, top])


@solid_bounds.register
def _(solid: ExtrusionSolid, dim):
    a, b, w = _PLANE_AXES[solid.axis]
    poly = np.asarray(solid.polygon, float)
    lo, hi = np.empty(3), np.empty(3)
    lo[[a, b]], hi[[a, b]] = poly.min(axis=0), poly.max(axis=0)
    lo[w], hi[w] = solid.range
    return lo, hi


@solid_bounds.register
def _(solid: UnionSolid, dim):
    corners = [solid_bounds(s, dim) for s in solid.parts]
    return np.min([c[0] for c in corners], axis=0), np.max([c[1] for c in corners], axis=0)


@solid_bounds.register
def _(solid: DifferenceSolid, dim):
    return solid_bounds(solid.base, dim)


def scene_distance(solids, p: np.ndarray) -> np.ndarray:
    """Distance to the union of all solids of a scene (+inf when there are none)."""
    if not solids:
        return np.full(p.shape[0], np.inf)
    return np.min([signed_distance(s, p) for s in solids], axis=0)

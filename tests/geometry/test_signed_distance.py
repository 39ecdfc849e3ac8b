"""Signed distances of the solid primitives (mpsframe.geometry.sdf) at known points:
negative inside, positive outside, exact values for boxes, tanks, bed profiles and prisms;
union is the minimum; difference has the right sign everywhere and the exact depth inside."""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import TypeAdapter

from mpsframe.config.models import Solid
from mpsframe.geometry.sdf import scene_distance, signed_distance, solid_bounds

SOLID = TypeAdapter(Solid)


def sd(spec: dict, pts) -> np.ndarray:
    return signed_distance(SOLID.validate_python(spec), np.atleast_2d(np.asarray(pts, float)))


def box_sdf(p, lo, hi):
    """Independent exact box SDF: outside the Euclidean distance to the box, inside minus
    the distance to the nearest face."""
    p = np.atleast_2d(p)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    below = np.maximum(lo - p, 0.0)
    above = np.maximum(p - hi, 0.0)
    out = np.linalg.norm(below + above, axis=1)
    inside = np.all((p >= lo) & (p <= hi), axis=1)
    face = np.minimum(p - lo, hi - p).min(axis=1)
    return np.where(inside, -face, out)


@pytest.mark.parametrize("pt, expected", [
    ((1.0, 0.5), -0.5), ((1.9, 0.5), -0.1), ((3.0, 0.5), 1.0), ((3.0, 2.0), math.sqrt(2.0)),
    ((1.0, 1.0), 0.0), ((-1.0, -1.0), math.sqrt(2.0)), ((0.2, 0.9), -0.1),
])
def test_box_2d(pt, expected):
    assert sd({"type": "box", "min": [0, 0], "max": [2, 1]}, pt)[0] == pytest.approx(expected, abs=1e-12)


def test_box_3d_and_random_points():
    spec = {"type": "box", "min": [0, 0, 0], "max": [1, 2, 3]}
    assert sd(spec, (0.5, 1, 1.5))[0] == pytest.approx(-0.5)
    assert sd(spec, (2, 1, 1.5))[0] == pytest.approx(1.0)
    assert sd(spec, (2, 3, 4))[0] == pytest.approx(math.sqrt(3))
    p = np.random.default_rng(0).uniform(-1, 4, (500, 3))
    assert np.allclose(sd(spec, p), box_sdf(p, [0, 0, 0], [1, 2, 3]), atol=1e-12)


@pytest.mark.parametrize("pt, expected", [
    ((0.5, 0.5), 0.5), ((0.5, 0.9), 0.5), ((0.5, 5.0), 0.5), ((0.1, 0.5), 0.1), ((0.5, 0.2), 0.2),
    ((-0.2, 0.5), -0.2), ((0.5, -0.3), -0.3), ((-0.3, -0.4), -0.5), ((1.2, 3.0), -0.2), ((-0.1, 50.0), -0.1),
])
def test_tank_2d_open_top(pt, expected):
    """Solid = everything outside the interior extended upwards: sides and bottom only.
    (The open top is a box 1e6 m high, which costs ~1e-11 m of rounding: abs 1e-9.)"""
    assert sd({"type": "tank", "min": [0, 0], "max": [1, 1]}, pt)[0] == pytest.approx(expected, abs=1e-9)


def test_tank_3d():
    spec = {"type": "tank", "min": [0, 0, 0], "max": [1, 2, 1]}
    assert sd(spec, (0.5, 1.0, 0.2))[0] == pytest.approx(0.2)
    assert sd(spec, (0.5, 1.0, 10.0))[0] == pytest.approx(0.5)
    assert sd(spec, (0.5, -0.1, 0.5))[0] == pytest.approx(-0.1)
    assert sd(spec, (0.5, 1.0, -0.25))[0] == pytest.approx(-0.25)


BED = {"type": "bed_profile", "points": [[0, 0], [1, 0], [2, 1], [3, 1]]}


@pytest.mark.parametrize("pt, expected", [
    ((0.5, 0.5), 0.5), ((0.5, -0.25), -0.25), ((2.5, 0.5), -0.5), ((-5.0, 1.0), 1.0), ((10.0, 0.5), -0.5),
    ((1.5, 0.5), 0.0), ((1.0, 1.0), 1 / math.sqrt(2)), ((1.5, 0.0), -0.5 / math.sqrt(2)), ((2.5, 1.3), 0.3),
])
def test_bed_profile(pt, expected):
    assert sd(BED, pt)[0] == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("axis, polygon, rng", [
    ("z", [[0, 0], [1, 0], [1, 3], [0, 3]], [0, 2]),  # (x, y) over z
    ("y", [[0, 0], [1, 0], [1, 2], [0, 2]], [0, 3]),  # (x, z) over y
    ("x", [[0, 0], [3, 0], [3, 2], [0, 2]], [0, 1]),  # (y, z) over x
])
def test_extrusion_of_rectangle_is_the_box(axis, polygon, rng):
    """Box x in [0,1], y in [0,3], z in [0,2] as a prism along each axis."""
    spec = {"type": "extrusion", "polygon": polygon, "axis": axis, "range": rng}
    p = np.random.default_rng(1).uniform(-1.5, 4.5, (800, 3))
    assert np.allclose(sd(spec, p), box_sdf(p, [0, 0, 0], [1, 3, 2]), atol=1e-12)


@pytest.mark.parametrize("pt, expected", [
    ((0.5, 0.5, 0.5), -0.5), ((0.5, 0.5, 0.9), -0.1), ((2.0, 2.0, 0.5), math.sqrt(2)),
    ((0.5, 0.5, 1.5), 0.5), ((1.0, 0.9, 0.5), -0.1 / math.sqrt(2)), ((-1.0, 0.5, 2.0), math.sqrt(2)),
])
def test_extrusion_triangle(pt, expected):
    spec = {"type": "extrusion", "polygon": [[0, 0], [2, 0], [0, 2]], "axis": "z", "range": [0, 1]}
    assert sd(spec, pt)[0] == pytest.approx(expected, abs=1e-12)


def test_union_is_minimum():
    spec = {"type": "union", "parts": [{"type": "box", "min": [0, 0], "max": [1, 1]},
                                       {"type": "box", "min": [2, 0], "max": [3, 1]}]}
    assert sd(spec, (1.5, 0.5))[0] == pytest.approx(0.5)
    assert sd(spec, (0.5, 0.5))[0] == pytest.approx(-0.5)
    assert sd(spec, (2.9, 0.5))[0] == pytest.approx(-0.1)
    assert sd(spec, (1.5, 2.0))[0] == pytest.approx(math.hypot(0.5, 1.0))
    p = np.random.default_rng(2).uniform(-1, 4, (300, 2))
    ref = np.minimum(box_sdf(p, [0, 0], [1, 1]), box_sdf(p, [2, 0], [3, 1]))
    assert np.allclose(sd(spec, p), ref, atol=1e-12)


NOTCH = {"type": "difference", "base": {"type": "box", "min": [0, 0], "max": [4, 2]},
         "subtract": [{"type": "box", "min": [1, 1], "max": [3, 3]}]}


@pytest.mark.parametrize("pt, expected", [
    ((2.0, 1.5), 0.5),  # in the notch: 0.5 above its floor
    ((2.0, 0.5), -0.5),  # below the notch floor
    ((0.5, 1.5), -0.5),  # in the left shoulder
    ((0.8, 1.5), -0.2),  # 0.2 from the notch side
    ((5.0, 1.0), 1.0),
    ((3.5, 0.2), -0.2),
])
def test_difference_known_points(pt, expected):
    assert sd(NOTCH, pt)[0] == pytest.approx(expected, abs=1e-12)


def test_difference_sign_everywhere_and_depth_inside():
    p = np.random.default_rng(3).uniform(-1, 5, (3000, 2))
    d = sd(NOTCH, p)
    in_base = np.all((p > 0) & (p < [4, 2]), axis=1)
    in_notch = np.all((p > [1, 1]) & (p < [3, 3]), axis=1)
    solid = in_base & ~in_notch
    margin = np.abs(box_sdf(p, [0, 0], [4, 2])) > 1e-9
    assert np.all(d[solid & margin] < 0) and np.all(d[~solid & margin] > 0)
    # inside, the depth is exactly the distance to the nearer of base faces and notch
    depth = np.minimum(-box_sdf(p, [0, 0], [4, 2]), box_sdf(p, [1, 1], [3, 3]))
    assert np.allclose(d[solid], -depth[solid], atol=1e-12)


def test_scene_distance_union_of_solids_and_empty():
    solids = [SOLID.validate_python({"type": "box", "min": [0, 0], "max": [1, 1]}),
              SOLID.validate_python({"type": "tank", "min": [0, 0], "max": [3, 1]})]
    p = np.array([[0.5, 0.5], [2.0, 0.5], [2.0, -0.5]])
    assert np.allclose(scene_distance(solids, p), [-0.5, 0.5, -0.5])
    assert np.all(np.isinf(scene_distance([], p)))


@pytest.mark.parametrize("spec, dim", [
    ({"type": "box", "min": [0.2, 0.1], "max": [0.5, 0.3]}, 2),
    ({"type": "tank", "min": [0.0, 0.0], "max": [1.0, 0.5]}, 2),
    ({"type": "bed_profile", "points": [[0.0, 0.1], [0.4, 0.3], [1.0, 0.0]]}, 2),
    ({"type": "extrusion", "axis": "y", "polygon": [[0.1, 0.0], [0.6, 0.0], [0.3, 0.4]], "range": [0.2, 0.7]}, 3),
    ({"type": "union", "parts": [{"type": "box", "min": [0.0, 0.0, 0.0], "max": [0.2, 0.2, 0.2]},
                                 {"type": "box", "min": [0.5, 0.6, 0.1], "max": [0.9, 0.8, 0.3]}]}, 3),
    ({"type": "difference", "base": {"type": "box", "min": [0.1, 0.1], "max": [0.9, 0.7]},
      "subtract": [{"type": "box", "min": [0.3, 0.3], "max": [0.5, 0.9]}]}, 2),
])
def test_solid_bounds_hold_every_point_inside_the_solid(spec, dim):
    """The box resolve uses to refuse a solid wholly beyond the domain: every point of the
    solid (signed distance <= 0) lies in it, and for the bounded solids it is tight."""
    solid = SOLID.validate_python(spec)
    lo, hi = solid_bounds(solid, dim)
    pts = np.random.default_rng(1).uniform(-0.5, 1.5, size=(200_000, dim))
    inside = signed_distance(solid, pts) <= 0
    assert inside.any()
    assert np.all((pts[inside] >= lo) & (pts[inside] <= hi))
    finite = np.isfinite(lo) & np.isfinite(hi)
    if finite.any():  # tight: the solid reaches within 0.05 m of each finite face
        assert np.all(pts[inside].min(axis=0)[finite] < lo[finite] + 0.05)
        assert np.all(pts[inside].max(axis=0)[finite] > hi[finite] - 0.05)

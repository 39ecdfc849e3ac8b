"""Particle generation on the cubic lattice (mpsframe.geometry.lattice.build_particles):
exact fluid counts for lattice-aligned boxes, fluid removed inside solids, wall and dummy
layers at the right depth (checked against an independent enumeration of the lattice),
outward normals, and a 3D channel carved out of a big block by difference."""
from __future__ import annotations

import numpy as np
import pytest

from mpsframe.config.models import Scene
from mpsframe.geometry.lattice import DUMMY, FLUID, WALL, build_particles

L0 = 0.02


def scene(dim, domain, fluid, solids=(), **kw) -> Scene:
    return Scene.model_validate({"dimension": dim, "domain": {"min": domain[0], "max": domain[1]},
                                 "fluid": [{"min": f[0], "max": f[1]} for f in fluid], "solids": list(solids), **kw})


def lattice_points(lo, hi, l0):
    """Every (i + 1/2) l0 point in [lo, hi] (independent of geometry.lattice)."""
    axes = []
    for a, b in zip(lo, hi):
        i = np.arange(int(np.floor(a / l0)) - 2, int(np.ceil(b / l0)) + 2)
        c = (i + 0.5) * l0
        axes.append(c[(c >= a - 1e-9 * l0) & (c <= b + 1e-9 * l0)])
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def on_lattice(x, l0):
    k = x / l0 - 0.5
    return np.allclose(k, np.round(k), atol=1e-9)


@pytest.mark.parametrize("dim, size, l0, expected", [
    (2, (0.6, 0.4), 0.02, 30 * 20),
    (2, (0.5, 0.5), 0.05, 10 * 10),
    (3, (0.2, 0.1, 0.1), 0.02, 10 * 5 * 5),
    (3, (0.29, 0.2, 0.12), 0.04, 7 * 5 * 3),  # 0.29/0.04 = 7.25: not aligned in x, points with (i+1/2) l0 <= 0.29
])
def test_fluid_box_count(dim, size, l0, expected):
    hi = list(size[:-1]) + [2 * size[-1]]
    ps = build_particles(scene(dim, ([0.0] * dim, hi), [([0.0] * dim, list(size))]), l0, 3, 0)
    c = ps.counts()
    assert c == {"fluid": expected, "wall": 0, "dummy": 0}
    assert on_lattice(ps.x, l0)
    assert np.all(ps.x >= 0) and np.all(ps.x <= np.asarray(size))
    assert np.all(ps.v == 0) and ps.x.shape == (expected, dim)


def test_fluid_inside_solid_removed():
    obstacle = {"type": "box", "min": [0.2, 0.0], "max": [0.3, 0.1]}
    tank = {"type": "tank", "min": [0.0, 0.0], "max": [0.6, 0.8]}
    ps = build_particles(scene(2, ([0, 0], [0.6, 0.8]), [([0, 0], [0.6, 0.4])], [tank, obstacle]), L0, 3, 0)
    fl = ps.x[ps.type == FLUID]
    assert fl.shape[0] == 30 * 20 - 5 * 5
    assert not np.any(np.all((fl > [0.2, 0.0]) & (fl < [0.3, 0.1]), axis=1))
    # the obstacle's own surface layers became walls (it is far from the tank walls)
    w = ps.x[ps.type == WALL]
    assert np.sum(np.all((w > [0.2, 0.0]) & (w < [0.3, 0.1]), axis=1)) == 25  # 5 x 5, all within 3 l0


def _tank_depth(p, lo, hi):
    """Independent depth inside the tank solid (complement of [lo, hi] extended upwards):
    distance to the interior; 0 for points of the interior."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float).copy()
    hi[-1] = np.inf
    gap = np.maximum(lo - p, 0) + np.maximum(p - hi, 0)
    return np.linalg.norm(gap, axis=1)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("wall_layers, dummy_layers", [(3, 0), (2, 1)])
def test_tank_walls_dummies_and_normals(dim, wall_layers, dummy_layers):
    lo = [0.0] * dim
    hi = [0.4, 0.32] if dim == 2 else [0.16, 0.12, 0.12]
    fluid_hi = list(hi[:-1]) + [hi[-1] / 2]
    tank = {"type": "tank", "min": lo, "max": hi}
    ps = build_particles(scene(dim, (lo, hi), [(lo, fluid_hi)], [tank]), L0, wall_layers, dummy_layers)
    assert on_lattice(ps.x, L0)
    # types sorted fluid, wall, dummy
    assert np.all(np.diff(ps.type) >= 0)
    depth = _tank_depth(ps.x, lo, hi)
    inside = np.all(ps.x > lo, axis=1) & np.all(ps.x[:, :-1] < hi[:-1], axis=1)
    fl, wa, du = ps.type == FLUID, ps.type == WALL, ps.type == DUMMY
    assert np.all(depth[fl] == 0) and np.all(inside[fl])
    assert np.all((depth[wa] > 0) & (depth[wa] < wall_layers * L0))
    assert np.all((depth[du] >= wall_layers * L0) & (depth[du] < (wall_layers + dummy_layers) * L0))
    # every lattice point of the extended domain in the wall band is a wall particle
    m = (wall_layers + dummy_layers) * L0
    grid = lattice_points(np.asarray(lo) - m, np.asarray(hi) + m, L0)
    gd = _tank_depth(grid, lo, hi)
    assert wa.sum() == np.sum((gd > 0) & (gd < wall_layers * L0))
    assert du.sum() == np.sum((gd >= wall_layers * L0) & (gd < m))
    fluid_expected = np.prod([round(h / L0) for h in fluid_hi])
    assert fl.sum() == fluid_expected
    # normals: unit for solids, zero for fluid; floor +z, left wall +x, right wall -x
    assert np.allclose(np.linalg.norm(ps.normal[~fl], axis=1), 1.0)
    assert np.all(ps.normal[fl] == 0)
    lateral_in = np.all((ps.x[:, :-1] > 0) & (ps.x[:, :-1] < hi[:-1]), axis=1)
    floor = ~fl & lateral_in & (ps.x[:, -1] < 0)
    up = np.zeros(dim)
    up[-1] = 1.0
    assert floor.sum() > 0 and np.allclose(ps.normal[floor], up, atol=1e-9)
    vert_in = (ps.x[:, -1] > 0)
    others_in = np.all((ps.x[:, 1:-1] > 0) & (ps.x[:, 1:-1] < hi[1:-1]), axis=1) if dim == 3 else np.ones(len(ps.x), bool)
    left = ~fl & vert_in & others_in & (ps.x[:, 0] < 0)
    right = ~fl & vert_in & others_in & (ps.x[:, 0] > hi[0])
    ex = np.zeros(dim)
    ex[0] = 1.0
    assert left.sum() > 0 and np.allclose(ps.normal[left], ex, atol=1e-9)
    assert right.sum() > 0 and np.allclose(ps.normal[right], -ex, atol=1e-9)
    if getattr(ps, "depth", None) is not None:  # depth of solids below the surface (m)
        assert np.allclose(ps.depth[~fl], depth[~fl], atol=1e-9)
        assert np.all(ps.depth[fl] == 0)


def _channel_distance(p, boxes):
    """Distance of points to the union of axis-aligned boxes (0 inside)."""
    d = np.full(p.shape[0], np.inf)
    for lo, hi in boxes:
        gap = np.maximum(np.asarray(lo) - p, 0) + np.maximum(p - np.asarray(hi), 0)
        d = np.minimum(d, np.linalg.norm(gap, axis=1))
    return d


def test_3d_difference_channel_walls_only_around_channel():
    """A big block minus an L-shaped channel (two boxes, open to the top beyond the domain):
    walls lie only around the channel (floor and sides), none along the big block's faces,
    which are far outside the generated region; normals of the channel floor point +z."""
    l0 = 0.04
    arm1 = ([0.12, 0.12, 0.12], [0.28, 0.6, 5.0])  # along y
    arm2 = ([0.12, 0.44, 0.12], [0.6, 0.6, 5.0])  # along x, joining at the far end
    solid = {"type": "difference", "base": {"type": "box", "min": [-10, -10, -10], "max": [10, 10, 10]},
             "subtract": [{"type": "box", "min": a, "max": b} for a, b in (arm1, arm2)]}
    domain = ([0.0, 0.0, 0.0], [0.72, 0.72, 0.4])
    wl = 2
    ps = build_particles(scene(3, domain, [(arm1[0], [0.28, 0.6, 0.24]), (arm2[0], [0.6, 0.6, 0.24])], [solid]), l0, wl, 0)
    fl, wa = ps.type == FLUID, ps.type == WALL
    dist = _channel_distance(ps.x, [arm1, arm2])
    assert np.all(dist[fl] == 0)
    assert np.all((dist[wa] > 0) & (dist[wa] < wl * l0))
    grid = lattice_points(np.asarray(domain[0]) - wl * l0, np.asarray(domain[1]) + wl * l0, l0)
    gd = _channel_distance(grid, [arm1, arm2])
    assert wa.sum() == np.sum((gd > 0) & (gd < wl * l0))
    assert ps.counts()["dummy"] == 0
    # fluid: 4 x 12 cells in arm 1 plus 8 x 4 in arm 2 outside arm 1, 3 layers deep
    assert fl.sum() == (4 * 12 + 8 * 4) * 3
    floor = wa & (ps.x[:, 2] < 0.12) & (np.all((ps.x[:, :2] > [0.12, 0.12]) & (ps.x[:, :2] < [0.28, 0.6]), axis=1))
    assert floor.sum() == 4 * 12 * wl
    assert np.allclose(ps.normal[floor], [0, 0, 1], atol=1e-9)
    # the outer wall of arm 1 (x < 0.12, away from the floor and the far end) points +x
    side = wa & (ps.x[:, 0] < 0.12) & (ps.x[:, 2] > 0.12) & (ps.x[:, 1] > 0.12) & (ps.x[:, 1] < 0.44)
    assert side.sum() > 0 and np.allclose(ps.normal[side], [1, 0, 0], atol=1e-9)


def test_block_layers_count_the_lattice_centres_a_box_holds():
    """The lattice fills whole layers of l0: 0.15 m holds 7 layers of 0.02 m (0.14 m),
    0.14 m exactly 7, and a 0.02 m layer none at l0 = 0.057 m."""
    from mpsframe.geometry.lattice import block_layers

    assert block_layers([28.5, 0.0], [38.0, 0.15], 0.02) == [475, 7]
    assert block_layers([0.0, 0.0], [1.0, 0.14], 0.02) == [50, 7]
    assert block_layers([0.0, 0.0, 0.0], [1.0, 1.0, 0.02], 0.4 / 7)[2] == 0


@pytest.mark.parametrize("top, acts", [(0.325, 0.32), (0.377, 0.38), (0.36, 0.36)])
def test_a_solid_face_acts_where_the_lattice_puts_walls_against_fluid(top, acts):
    """A step whose top lies between cell faces acts at the nearest one: its top wall
    centre sits l0/2 below it and the first fluid centre above the step l0/2 above it;
    the face of a step buried inside another solid acts nowhere."""
    from mpsframe.geometry.lattice import axis_aligned_faces, face_on_lattice

    tank = {"type": "tank", "min": [0.0, 0.0], "max": [1.0, 1.0]}
    step = {"type": "box", "min": [0.4, -0.1], "max": [0.8, top]}
    buried = {"type": "box", "min": [0.5, -0.1], "max": [0.6, 0.2]}  # inside the step
    sc = scene(2, ([0.0, 0.0], [1.0, 1.0]), [([0.0, 0.0], [1.0, 0.6])], [tank, step, buried])
    ps = build_particles(sc, L0, wall_layers=2, dummy_layers=1)
    on_step = (ps.x[:, 0] > 0.45) & (ps.x[:, 0] < 0.75)
    wall_top = ps.x[on_step & (ps.type == WALL), 1].max()
    fluid_bottom = ps.x[on_step & (ps.type == FLUID), 1].min()
    assert wall_top + 0.5 * L0 == pytest.approx(acts) and fluid_bottom - 0.5 * L0 == pytest.approx(acts)
    faces = {(axis, c): (lo, hi) for _, axis, c, lo, hi in axis_aligned_faces(sc.solids[1], 2, "solids[1]")}
    assert face_on_lattice(sc, 1, top, *faces[(1, top)], L0) == pytest.approx(acts)
    buried_faces = {(axis, c): (lo, hi) for _, axis, c, lo, hi in axis_aligned_faces(sc.solids[2], 2, "solids[2]")}
    assert face_on_lattice(sc, 1, 0.2, *buried_faces[(1, 0.2)], L0) is None


@pytest.mark.parametrize("l0", [0.4 / 7, 0.0571428571, 0.05714285714])
def test_a_face_through_lattice_centres_counts_the_same_for_any_rounding_of_l0(l0):
    """The building's side walls lie on lattice centres (y = +-31.5 l0 at l0 = 0.4/7);
    with l0 rounded at the tenth digit the raw distances there fall on either side of 0,
    which changed 1,029 of its wall particles.  A point on a face is a wall particle."""
    y_face = 31.5 * (0.4 / 7)  # 1.8 m
    tank = {"type": "tank", "min": [0.0, -y_face, 0.0], "max": [0.4, y_face, 0.6]}
    sc = scene(3, ([0.0, -y_face, 0.0], [0.4, y_face, 0.6]), [([0.0, -y_face, 0.0], [0.4, y_face, 0.2])], [tank])
    ps = build_particles(sc, l0, 3, 1)
    # y: 62 centres (-30.5 .. 30.5) l0 strictly between the faces; x: 7 in [0, 0.4); z: 3 in [0, 0.2)
    assert ps.counts()["fluid"] == 7 * 62 * 3
    w = ps.x[ps.type == WALL]
    on_face = np.isclose(np.abs(w[:, 1]), y_face, atol=1e-9)
    assert on_face.any()
    # both side faces are walls over the inside's x-z extent: 7 x 10 centres each below z = 0.6 m
    inside_xz = (w[:, 0] > 0) & (w[:, 0] < 0.4) & (w[:, 2] > 0) & (w[:, 2] < 0.6 - 0.25 * l0)
    assert np.count_nonzero(on_face & inside_xz & (w[:, 1] > 0)) == 7 * 10
    assert np.count_nonzero(on_face & inside_xz & (w[:, 1] < 0)) == 7 * 10
    ref = build_particles(sc, 0.4 / 7, 3, 1).counts()
    assert ps.counts() == ref


GATE_TANK = dict(domain=([0.0, 0.0], [1.0, 1.0]), solids=[{"type": "tank", "min": [0.0, 0.0], "max": [1.0, 1.0]}])
GATE = {"min": [0.4, 0.0], "max": [0.48, 0.5], "lift_speed": 1.0}


def test_a_gate_is_a_wall_of_its_own_that_leaves_the_fixed_walls_alone():
    held = build_particles(scene(2, fluid=[([0.0, 0.0], [0.4, 0.3])], gates=[GATE], **GATE_TANK), L0, 2, 0)
    plain = build_particles(scene(2, fluid=[([0.0, 0.0], [0.4, 0.3])], **GATE_TANK), L0, 2, 0)
    fixed = (held.type != FLUID) & (held.gate == 0)
    # the tank's walls, the bed under the gate included, are those of the scene without it
    np.testing.assert_array_equal(held.x[fixed], plain.x[plain.type != FLUID])
    own = held.gate == 1
    expected = lattice_points([0.4, 0.0], [0.48, 0.5], L0)  # 4 columns x 25 rows, all within 2 l0 of a face
    assert own.sum() == expected.shape[0] == 100 and np.all(held.type[own] == WALL)
    np.testing.assert_allclose(np.sort(held.x[own], axis=0), np.sort(expected, axis=0))
    upstream = own & np.isclose(held.x[:, 0], 0.41) & (held.x[:, 1] > 0.1) & (held.x[:, 1] < 0.4)
    np.testing.assert_allclose(held.normal[upstream], [[-1.0, 0.0]] * int(upstream.sum()), atol=1e-9)
    np.testing.assert_allclose(held.depth[upstream], 0.5 * L0)
    assert held.counts()["fluid"] == plain.counts()["fluid"] == 20 * 15


def test_fluid_is_not_filled_into_a_gate():
    ps = build_particles(scene(2, fluid=[([0.0, 0.0], [0.6, 0.3])], gates=[GATE], **GATE_TANK), L0, 2, 0)
    assert ps.counts()["fluid"] == 30 * 15 - 4 * 15
    water = ps.x[ps.type == FLUID]
    assert not np.any((water[:, 0] > 0.4) & (water[:, 0] < 0.48))


def test_a_scene_without_gates_carries_no_gate_field():
    assert build_particles(scene(2, fluid=[([0.0, 0.0], [0.4, 0.3])], **GATE_TANK), L0, 2, 0).gate is None


@pytest.mark.parametrize("top, fluid_expected", [(0.6, 0), (0.45, 1)])
def test_the_check_for_fluid_outside_solids_agrees_with_the_build(top, fluid_expected):
    """resolve's refusal of water wholly inside solids samples the box's sites; where one
    lattice row is left (a solid top at 0.45 m under water to 0.5 m) it finds it as the
    build does."""
    from mpsframe.geometry.lattice import any_site_outside_solids

    scene = Scene.model_validate({
        "dimension": 2, "domain": {"min": [0.0, 0.0], "max": [0.5, 1.0]},
        "fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.5]}],
        "solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
                   {"type": "box", "min": [0.0, 0.0], "max": [0.5, top]}]})
    built = build_particles(scene, 0.05, 2, 0)
    assert bool(np.count_nonzero(built.type == FLUID)) == bool(fluid_expected)
    assert any_site_outside_solids(scene.solids, scene.fluid[0].min, scene.fluid[0].max, 0.05, sample=3) == bool(fluid_expected)

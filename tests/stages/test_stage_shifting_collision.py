"""Shifting and collision stages (every registered one): a resting lattice is left alone;
plus the defining behaviour of the built-in ``fickian`` shift and ``pairwise`` collision."""
from __future__ import annotations

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.core.fields import FLUID, WALL
from mpsframe.stages.registry import REGISTRIES

SHIFTING = H.names("shifting") if "shifting" in REGISTRIES else []
COLLISION = H.names("collision")


def _build(kind, name, ctx, **params):
    cls = REGISTRIES[kind].get(name)
    stage = cls(cls.Params(**params))
    return stage, stage.build(ctx)


def _state(stage, x, v=None, ptype=None, surface=None):
    st = H.state_of(x, ptype=ptype, v=v, fields=set(stage.fields_read()) | set(stage.writes) | {"surface", "dv", "asymmetry"})
    if surface is not None:
        st["surface"][:] = surface
    return st


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", SHIFTING)
def test_shifting_leaves_resting_lattice(name, dim):
    ctx = H.make_context(dim)
    shape = (14, 10) if dim == 2 else (8, 8, 7)
    x, idx = H.block(shape)
    stage, run = _build("shifting", name, ctx)
    if run is None:
        return  # an empty slot ("none") assembles no phase
    v = np.random.default_rng(0).normal(0, 0.1, x.shape)
    st = _state(stage, x.copy(), v=v.copy(), surface=H.layers_inside(idx, shape) == 0)
    nb = H.neighbours(x, H.max_radius(ctx))
    run(st, nb, H.DT)
    interior = H.layers_inside(idx, shape) >= H.layers_for(H.RE_N)
    assert np.abs(st["x"][interior] - x[interior]).max() < 1e-12 * H.L0
    assert np.abs(st["x"] - x).max() <= 0.5 * H.L0  # never more than half a spacing
    assert np.array_equal(st["v"], v)


@pytest.mark.parametrize("dim", [2, 3])
def test_fickian_moves_a_displaced_particle_back(dim):
    assert "fickian" in SHIFTING, "the built-in shifting 'fickian' is not registered"
    ctx = H.make_context(dim)
    shape = (11, 11) if dim == 2 else (7, 7, 7)
    x, idx = H.block(shape)
    centre = np.flatnonzero((idx == np.asarray(shape) // 2).all(axis=1))[0]
    site = x[centre].copy()
    offset = np.zeros(dim)
    offset[0] = 0.2 * H.L0
    x[centre] += offset
    surface = H.layers_inside(idx, shape) == 0
    stage, run = _build("shifting", "fickian", ctx)
    p = stage.params
    st = _state(stage, x.copy(), surface=surface)
    run(st, H.neighbours(x, H.max_radius(ctx)), H.DT)
    moved = st["x"][centre] - x[centre]
    assert moved[0] < 0 and np.linalg.norm(moved) <= p.max_shift * H.L0 * (1 + 1e-12)
    assert np.abs(moved[1:]).max() < 1e-12 * H.L0  # along the displacement only (symmetry)
    assert np.linalg.norm(st["x"][centre] - site) < np.linalg.norm(offset)
    assert np.array_equal(st["x"][surface], x[surface])  # surface particles do not move


@pytest.mark.parametrize("name", COLLISION)
def test_collision_leaves_resting_lattice(name):
    ctx = H.make_context(2)
    x, idx = H.block((10, 10))
    stage, run = _build("collision", name, ctx)
    if run is None:
        return
    v = np.zeros_like(x)
    st = _state(stage, x.copy(), v=v.copy())
    run(st, H.neighbours(x, H.max_radius(ctx)), H.DT)
    assert np.array_equal(st["x"], x) and np.array_equal(st["v"], v)


def test_pairwise_collision_of_two_particles_and_a_wall():
    assert "pairwise" in COLLISION, "the built-in collision 'pairwise' is not registered"
    ctx = H.make_context(2)
    stage, run = _build("collision", "pairwise", ctx)
    e = stage.params.restitution
    d = 0.4 * H.L0  # closer than the default collision distance 0.5 l0
    assert d < stage.params.distance * H.L0
    # fluid-fluid head-on: momentum conserved, relative normal speed times e, reversed
    x = np.array([[0.0, 0.0], [d, 0.0]])
    v = np.array([[1.0, 0.3], [-1.0, 0.3]])
    st = _state(stage, x.copy(), v=v.copy())
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert np.allclose(st["v"].sum(axis=0), v.sum(axis=0), atol=1e-12)
    assert st["v"][1, 0] - st["v"][0, 0] == pytest.approx(e * 2.0, rel=1e-12)
    assert np.allclose(st["v"][:, 1], 0.3)  # tangential velocity untouched
    # separating pair: untouched
    st = _state(stage, x.copy(), v=-v.copy())
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert np.array_equal(st["v"], -v)
    # fluid onto a wall particle: the wall does not move, the fluid rebounds at e times its speed
    ptype = np.array([FLUID, WALL], np.int8)
    v = np.array([[1.0, 0.0], [0.0, 0.0]])
    st = _state(stage, x.copy(), v=v.copy(), ptype=ptype)
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert st["v"][0, 0] == pytest.approx(-e * 1.0, rel=1e-12)
    assert np.array_equal(st["v"][1], [0.0, 0.0]) and np.array_equal(st["x"][1], x[1])


def test_fickian_shift_points_from_crowded_to_sparse():
    """F_i (eq. 15) points away from the neighbours: a particle with a gap on its right
    (the column to its right removed) is shifted to the right."""
    assert "fickian" in SHIFTING, "the built-in shifting 'fickian' is not registered"
    ctx = H.make_context(2)
    x, idx = H.block((11, 11))
    keep = ~((idx[:, 0] == 6) & (np.abs(idx[:, 1] - 5) <= 1))  # a small hole right of the centre
    x, idx = np.ascontiguousarray(x[keep]), idx[keep]
    centre = np.flatnonzero((idx == [5, 5]).all(axis=1))[0]
    stage, run = _build("shifting", "fickian", ctx)
    nb = H.neighbours(x, H.max_radius(ctx))
    st = _state(stage, x.copy(), surface=H.layers_inside(idx, (11, 11)) == 0)
    run(st, nb, H.DT)
    assert st["x"][centre, 0] > x[centre, 0]


def test_pairwise_collision_without_walls_skips_wall_neighbours_only():
    ctx = H.make_context(2)
    stage, run = _build("collision", "pairwise", ctx, walls=False)
    d = 0.4 * H.L0
    # fluid onto a wall particle: passes untouched (the wall clearance keeps it out)
    x = np.array([[0.0, 0.0], [d, 0.0]])
    v = np.array([[1.0, 0.0], [0.0, 0.0]])
    st = _state(stage, x.copy(), v=v.copy(), ptype=np.array([FLUID, WALL], np.int8))
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert np.array_equal(st["v"], v)
    # fluid onto fluid: still collides
    v = np.array([[1.0, 0.0], [-1.0, 0.0]])
    st = _state(stage, x.copy(), v=v.copy())
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert st["v"][1, 0] - st["v"][0, 0] == pytest.approx(stage.params.restitution * 2.0, rel=1e-12)


def test_pairwise_collision_with_a_moving_wall_feels_only_its_normal_motion():
    """A plate sliding along its own face (a lifting gate) leaves the fluid beside it
    alone; a plate moving along its normal, into the fluid, throws it back."""
    ctx = H.make_context(2)
    stage, run = _build("collision", "pairwise", ctx)
    e = stage.params.restitution
    d = 0.4 * H.L0
    ptype = np.array([FLUID, WALL], np.int8)
    # the wall particle below and to the right of the fluid, its face looking left,
    # rising at 2 m/s: along the pair it approaches, but only tangentially to its face
    x = np.array([[0.0, 0.0], [d * 0.6, -d * 0.8]])
    st = _state(stage, x.copy(), v=np.array([[0.0, 0.0], [0.0, 2.0]]), ptype=ptype)
    st["normal"][1] = [-1.0, 0.0]
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert np.array_equal(st["v"][0], [0.0, 0.0])
    # the same plate moving left, into the fluid, at 1 m/s, head-on
    x = np.array([[0.0, 0.0], [d, 0.0]])
    st = _state(stage, x.copy(), v=np.array([[0.0, 0.0], [-1.0, 0.0]]), ptype=ptype)
    st["normal"][1] = [-1.0, 0.0]
    run(st, H.neighbours(x, 2 * H.L0), H.DT)
    assert st["v"][0, 0] == pytest.approx(-(1.0 + e), rel=1e-12) and st["v"][0, 1] == 0.0


def test_pairwise_collision_along_the_wall_normal_removes_no_velocity_along_the_wall():
    """A fluid particle sliding over a flat bed (three wall particles within the collision
    distance, the bed's normal +y) while sinking into it: along the pair lines the wall
    particle ahead brakes it; along the normal (``wall_normal``) its speed along the bed
    is kept and its sinking speed reversed once, times e, however many wall particles
    are in reach."""
    ctx = H.make_context(2)
    ptype = np.array([FLUID, WALL, WALL, WALL], np.int8)
    x = np.array([[0.0, 0.9 * H.L0], [-0.3 * H.L0, 0.0], [0.0, 0.0], [0.3 * H.L0, 0.0]])
    v = np.array([[2.0, -0.5], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    result = {}
    for wall_normal in (False, True):
        stage, run = _build("collision", "pairwise", ctx, distance=1.0, wall_normal=wall_normal)
        st = _state(stage, x.copy(), v=v.copy(), ptype=ptype)
        st["normal"][1:] = [0.0, 1.0]
        run(st, H.neighbours(x, 2 * H.L0), H.DT)
        result[wall_normal] = st["v"][0].copy()
    e = stage.params.restitution
    assert result[False][0] < 2.0 - 0.1, result[False]  # braked by the wall particle ahead
    assert result[True][0] == 2.0, result[True]
    assert result[True][1] == pytest.approx(0.5 * e, rel=1e-12)
    # moving away from the wall, or along it: untouched
    for vy in (0.0, 0.5):
        st = _state(stage, x.copy(), v=np.array([[2.0, vy], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]), ptype=ptype)
        st["normal"][1:] = [0.0, 1.0]
        run(st, H.neighbours(x, 2 * H.L0), H.DT)
        assert np.array_equal(st["v"][0], [2.0, vy])

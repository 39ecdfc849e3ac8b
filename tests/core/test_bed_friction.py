"""Manning bed friction spread over the column (core.bed_friction): the column depth is
exact on resting lattices (2D and 3D, at their edges, across a step, on a sloping bed),
close on a disturbed one, and
the deceleration is the implicit Manning factor with that depth, along the plan only."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from mpsframe.core.bed_friction import apply_manning_friction, column_depths

L0 = 0.02


def lattice(counts, dim):
    """Fluid columns of counts[k] particles over plan cell k (3D: a row of 6 in y)."""
    pts = []
    ny = 6 if dim == 3 else 1
    for k, c in enumerate(counts):
        for j, m in itertools.product(range(ny), range(c)):
            plan = [(k + 0.5) * L0] + ([(j + 0.5) * L0] if dim == 3 else [])
            pts.append(plan + [(m + 0.5) * L0])
    return np.array(pts), np.zeros(len(pts), np.int8)


@pytest.mark.parametrize("dim", [2, 3])
def test_depth_exact_on_a_resting_lattice(dim):
    x, t = lattice([10] * 12, dim)
    h = np.zeros(x.shape[0])
    column_depths(x, t, L0, L0, h)
    assert np.allclose(h, 10 * L0, rtol=1e-12)


def test_depth_follows_a_step():
    counts = [5] * 10 + [20] * 10
    x, t = lattice(counts, 2)
    h = np.zeros(x.shape[0])
    column_depths(x, t, L0, L0, h)
    col = np.floor(x[:, 0] / L0).astype(int)
    assert np.allclose(h[col < 10], 5 * L0) and np.allclose(h[col >= 10], 20 * L0)


def test_depth_of_a_disturbed_column_and_a_sloping_bed():
    """Particles jittered by 0.2 l0 keep the depth within 0.4 l0; a column standing on
    a bed that rises 0.3 m is as deep as it is (bottom to top), not as high."""
    rng = np.random.default_rng(0)
    x, t = lattice([10] * 12, 2)
    x = x + rng.uniform(-0.2 * L0, 0.2 * L0, x.shape)
    h = np.zeros(x.shape[0])
    column_depths(x, t, L0, L0, h)
    assert np.all(np.abs(h - 10 * L0) <= 0.4 * L0 + 1e-12)
    x, t = lattice([10] * 12, 2)
    x[:, 1] += 0.3 * x[:, 0] / x[:, 0].max()
    column_depths(x, t, L0, L0, h)
    assert np.allclose(h, 10 * L0)


def test_walls_ignored_and_get_zero():
    x, t = lattice([4] * 6, 2)
    t[:6] = 1  # a few wall particles
    h = np.full(x.shape[0], -1.0)
    column_depths(x, t, L0, L0, h)
    assert np.all(h[:6] == 0.0) and np.all(h[6:] > 0)


@pytest.mark.parametrize("dim", [2, 3])
def test_implicit_manning_deceleration_along_the_plan(dim):
    rng = np.random.default_rng(3)
    v = rng.normal(0, 1.0, (50, dim))
    t = np.zeros(50, np.int8)
    t[-5:] = 1
    depth = rng.uniform(0.0, 0.3, 50)
    v0 = v.copy()
    n, g, dt = 0.0125, 9.8, 0.002
    apply_manning_friction(v, t, depth, n, g, L0, dt)
    u = np.linalg.norm(v0[:, :-1], axis=1)
    h = np.maximum(depth, L0)
    factor = 1 / (1 + dt * g * n * n * u / h ** (4 / 3))
    fluid = t == 0
    assert np.allclose(v[fluid, :-1], v0[fluid, :-1] * factor[fluid, None], rtol=1e-12)
    assert np.array_equal(v[:, -1], v0[:, -1])  # the vertical velocity is the pressure's business
    assert np.array_equal(v[~fluid], v0[~fluid])
    assert np.all(factor[fluid] < 1)

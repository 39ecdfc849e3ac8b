"""core/skin: each fluid particle's skin follows the fastest fluid within reach of it,
walls get none, the cap holds; count_outrun counts the particles that moved farther
than their skin."""
from __future__ import annotations

import numpy as np
import pytest

from mpsframe.core.skin import count_outrun, local_skins


@pytest.mark.parametrize("dim", [2, 3])
def test_a_fast_particle_widens_the_skins_within_its_reach_only(dim):
    rng = np.random.default_rng(5)
    n = 2000
    x = rng.uniform(0, 2.0, (n, dim))
    v = np.zeros((n, dim))
    ptype = np.zeros(n, dtype=np.int8)
    ptype[:300] = 1  # walls
    fast = 1000
    v[fast, 0] = 3.0
    dt, g, factor, reach = 0.002, 9.8, 2.0, 0.1
    cap = 0.9 * factor * dt * (3.0 + g * dt)  # the fastest are capped
    skin = np.empty(n)
    mean = local_skins(x, v, ptype, reach, dt, g, factor, cap, skin)
    at_rest = factor * dt * (g * dt)
    dist = np.linalg.norm(x - x[fast], axis=1)
    fluid = ptype == 0
    assert np.all(skin[~fluid] == 0.0)
    near = fluid & (dist < reach)
    assert near.sum() > 1 and np.all(skin[near] == cap)  # every fluid particle within reach
    far = fluid & (dist > 2 * reach * np.sqrt(dim))  # beyond the 3^D cells around the fast one
    assert far.sum() > 1000 and np.allclose(skin[far], at_rest, rtol=1e-12)
    assert mean == pytest.approx(skin[fluid].mean())
    assert np.all(skin <= cap)


def test_count_outrun_counts_the_particles_beyond_their_skin():
    x_built = np.zeros((5, 3))
    skin = np.array([0.1, 0.1, 0.0, 0.2, 0.05])
    x = x_built.copy()
    assert count_outrun(x, x_built, skin) == 0  # no motion, a zero skin included
    x[0, 0] = 0.099
    x[1] = [0.06, 0.06, 0.06]  # 0.104 > 0.1
    x[2, 2] = 1e-12  # a wall that moved at all
    x[3, 1] = -0.2  # exactly at its skin: still covered
    assert count_outrun(x, x_built, skin) == 2

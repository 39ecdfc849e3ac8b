"""The ``min_dynamic`` reference of the corrected gradient: exact for the hydrostatic
field on any particle arrangement (no repulsion at rest), repulsive where the dynamic
pressure peaks."""
from __future__ import annotations

import numpy as np

from mpsframe.core.neighbours import build_neighbour_list
from mpsframe.core.state import NeighbourList, ParticleState
from mpsframe.stages.gradient.corrected_khayyer2011 import Corrected, CorrectedParams

from lattice_helpers import make_context


def block(n=14, l0=0.1, jitter=0.0, seed=0):
    xs = (np.arange(n) + 0.5) * l0
    x = np.array([(a, b) for a in xs for b in xs])
    x += np.random.default_rng(seed).uniform(-jitter, jitter, x.shape) * l0
    return x


def gradient(x, p, ctx):
    st = ParticleState.from_arrays(x, np.zeros(len(x), np.int8))
    st.arrays["p"][:] = p
    st.ensure(["grad_p"])
    start, index = build_neighbour_list(x, ctx.re_grad + 1e-9)
    fn = Corrected(CorrectedParams(reference="min_dynamic")).build(ctx)
    fn(st, NeighbourList(start, index, ctx.re_grad), 0.001)
    return st["grad_p"]


def interior(x, l0=0.1, n=14):
    return np.all((x > 3 * l0) & (x < (n - 3) * l0), axis=1)


def test_hydrostatic_field_is_exact_on_a_jittered_lattice():
    ctx = make_context(2, l0=0.1)
    x = block(jitter=0.2)
    p = 2.0e4 + x @ (ctx.rho * ctx.gravity)
    g = gradient(x, p, ctx)
    np.testing.assert_allclose(g[interior(x)], np.tile(ctx.rho * ctx.gravity, (interior(x).sum(), 1)), atol=1e-6 * 9800)


def test_a_dynamic_pressure_peak_pushes_neighbours_away():
    ctx = make_context(2, l0=0.1)
    x = block(jitter=0.05, seed=1)
    p = 2.0e4 + x @ (ctx.rho * ctx.gravity)
    g0 = gradient(x, p, ctx)
    centre = np.argmin(np.linalg.norm(x - 0.7, axis=1))
    p2 = p.copy()
    p2[centre] += 5.0e3
    g = gradient(x, p2, ctx)
    # a neighbour to the right of the peak is pushed right (force = -grad P)
    right = np.argmin(np.linalg.norm(x - (x[centre] + [0.1, 0.0]), axis=1))
    assert -(g[right, 0] - g0[right, 0]) > 0

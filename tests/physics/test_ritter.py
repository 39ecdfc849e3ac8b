"""Dry-bed dam break (configs/ritter2d.yaml: 0.4 m of still water behind x = 0, the 3D
configs' stages, l0 = 0.05 m, eight layers) against Ritter's exact solution.

The particle front lags Ritter's tip (0.6 of 2 sqrt(g h0) t at this l0, README "Front
speed against resolution") because a layer thinner than about half a particle cannot
exist on the lattice; these tests show that the rest of the wave is Ritter's: the
depth where the exact wave is at least l0/2 deep, and the place where it is l0/2 deep.
Default suite: about 2 s of stepping.
"""
from __future__ import annotations

import numpy as np
import pytest

from _sim import advance_to, fluid, simulation
from mpsframe.report.estimators import depth_at
from mpsframe.report.exact import ritter_depth, ritter_position_of_depth

H0, G, X_GATE, X_MIN, X_MAX = 0.4, 9.8, 0.0, -4.0, 6.0  # m, m/s^2, m: configs/ritter2d.yaml
TIMES = (1.0, 1.5)  # s: the negative wave reaches the back wall at 2.0 s


@pytest.fixture(scope="module")
def profiles():
    """``{t: (stations, model depth, exact depth)}`` (m) and l0 (m), with the gauges' window
    of 2 l0, stations kept one window clear of the end walls."""
    sim = simulation("ritter2d.yaml")
    l0 = sim.ctx.l0
    n_fluid = int(fluid(sim).sum())
    out = {}
    for t in TIMES:
        advance_to(sim, t)
        x = np.arange(X_MIN + 2 * l0, X_MAX - 2 * l0, l0 / 2)
        h = np.nan_to_num(depth_at(sim.state["x"], sim.state["type"], x, l0, 2 * l0)["depth"])
        out[t] = (x, h, ritter_depth(x, t, X_GATE, H0, G))
    assert int(fluid(sim).sum()) == n_fluid  # nothing thrown out of the tank
    return out, l0


@pytest.mark.parametrize("t", TIMES)
def test_depth_follows_ritter_where_the_wave_is_half_a_particle_deep(profiles, t):
    # measured: mean error 2.5 % of h0 (1 cm, 0.2 l0) at 1.0 and 1.5 s
    prof, l0 = profiles
    x, h, exact = prof[t]
    resolved = exact >= 0.5 * l0
    err = np.abs(h[resolved] - exact[resolved])
    assert err.mean() < 0.05 * H0, (err.mean(), x[resolved][np.argmax(err)])


@pytest.mark.parametrize("t", TIMES)
def test_the_wave_is_half_a_particle_deep_where_ritter_says(profiles, t):
    # measured: 2.42 m against the exact 2.47 m at 1.0 s, 3.82 against 3.71 m at 1.5 s
    # (1.3 and 1.9 % of the tip's travel); the tip itself is at 3.96 and 5.94 m
    prof, l0 = profiles
    x, h, _ = prof[t]
    model = x[h >= 0.5 * l0].max()
    exact = ritter_position_of_depth(0.5 * l0, t, X_GATE, H0, G)
    tip = 2.0 * np.sqrt(G * H0) * t
    assert abs(model - exact) < 0.05 * tip, (model, exact, tip)

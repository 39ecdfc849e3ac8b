"""A tank whose water ends half-way through a lattice layer, filled by volume
(``fill: volume``, mpsframe/geometry/lattice.py): the top layer stands at every other
site.  The column then weighs what its stated depth weighs and its surface stays where
it was put; the sparse top costs some of the stillness of whole layers (measured: the
top particles drop towards the gaps at up to 0.17 m/s in the first 0.25 s, and the
surface moves at 0.02-0.06 m/s after 1 s, against 0.011 m/s with whole layers; the
paper's stages boil at 0.5-1.8 m/s).  The shipped Case A config fills its 0.75 m
reservoir and 0.15 m pool this way at l0 = 0.02 m.  configs/tank2d.yaml at
0.5 x 0.9875 m (39.5 layers of 0.025 m), 5 s; about 20 s."""
from __future__ import annotations

import numpy as np
from _sim import advance_to, fluid, simulation

from mpsframe.core.gauges import measure_depths

RHO_G = 1000.0 * 9.8
H = 0.9875  # m, 39.5 layers of l0 = 0.025 m


def test_a_half_filled_top_layer_settles_and_holds_its_depth():
    sim = simulation("tank2d.yaml", f"scene.fluid=[{{min: [0.0, 0.0], max: [0.5, {H}], fill: volume}}]")
    l0 = sim.ctx.l0
    f = fluid(sim)
    assert f.sum() == 20 * 39 + 10  # 39 whole layers and every other site of the 40th: 0.5 m x H / l0^2
    speeds, depths = [], []
    centre, depth = np.array([[0.25]]), np.zeros(1)  # the config's gauge, its window 2 l0

    def sample(s):
        speeds.append((s.t, float(np.linalg.norm(s.state["v"][fluid(s)], axis=1).max())))
        measure_depths(s.state["x"], s.state["type"], centre, 2.0 * l0, l0, depth)
        depths.append(float(depth[0]))

    advance_to(sim, 5.0, sample)
    t, v = np.array(speeds).T
    assert v.max() < 0.2, f"largest speed {v.max():.3f} m/s"  # a settling, not a boil
    assert v[t > 1.0].max() < 0.1, f"largest speed after 1 s {v[t > 1.0].max():.3f} m/s"
    # the surface stays where the volume puts it: the centre gauge within a quarter of a layer
    assert np.abs(np.array(depths) - H).max() < 0.25 * l0, max(depths)
    x = sim.state["x"][fluid(sim)]
    bottom = x[:, 1] < l0
    p_bottom = float(sim.state["p"][fluid(sim)][bottom].mean())
    # the column weighs what its volume weighs: the bottom layer, l0/2 up, at rho g (H - l0/2)
    assert abs(p_bottom - RHO_G * (H - l0 / 2)) / (RHO_G * H) < 0.02, p_bottom / (RHO_G * (H - l0 / 2))

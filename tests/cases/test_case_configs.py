"""Every config in configs/ validates, builds the particles it should, and runs.

Particle counts are checked against an independent count of lattice centres inside
the stated fluid volumes (minus solids), and against volume / l0^D.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.geometry.lattice import build_particles

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
ALL = sorted(p.name for p in CONFIGS.glob("*.yaml"))


def centres(lo: float, hi: float, l0: float) -> np.ndarray:
    """Lattice centres (i + 1/2) l0 in [lo, hi)."""
    i = np.arange(np.floor(lo / l0) - 1, np.ceil(hi / l0) + 1)
    c = (i + 0.5) * l0
    return c[(c >= lo - 1e-9 * l0) & (c < hi - 1e-9 * l0)]


def particle_counts(name: str) -> tuple[dict[str, int], float]:
    """(counts by particle type, l0 in m) of a config as shipped, without stepping."""
    cfg = resolve_file(CONFIGS / name).config
    l0 = cfg.numerics.l0
    return build_particles(cfg.scene, l0, cfg.numerics.wall_layers, cfg.numerics.dummy_layers).counts(), l0


def test_every_config_is_listed():
    assert {"cadam2d.yaml", "bend90.yaml", "building3d.yaml", "collapse2d.yaml", "tank2d.yaml"} <= set(ALL)


@pytest.mark.parametrize("name", [n for n in ALL if n != "bend90.yaml"])
def test_config_validates_and_runs_two_steps(name):
    overrides = ["numerics.l0=0.05"] if name in ("cadam2d.yaml", "building3d.yaml") else []
    sim = build_simulation(resolve_file(CONFIGS / name, overrides))
    for _ in range(2):
        sim.step(sim.choose_dt())
    assert sim.step_index == 2 and np.isfinite(sim.state["p"]).all()


def test_bend90_runs_two_steps_coarse():
    sim = build_simulation(resolve_file(CONFIGS / "bend90.yaml", ["numerics.l0=0.06"]))
    for _ in range(2):
        sim.step(sim.choose_dt())
    assert sim.step_index == 2


def test_cadam2d_counts_at_paper_resolution():
    counts, l0 = particle_counts("cadam2d.yaml")
    n_fluid = counts["fluid"]
    # reservoir: 15.5 m x 0.75 m; pool: 0.15 m deep from the sill's falling face to x = 38 m.
    # 0.75 and 0.15 m are 37.5 and 7.5 layers at 0.02 m: the config fills by volume, so the
    # layer at 0.75 m (0.15 m) holds every other lattice site
    xs, zs = centres(0.0, 15.5, l0), centres(0.0, 0.75 + 0.5 * l0, l0)
    reservoir = xs.size * (zs.size - 1) + xs.size // 2
    px, pz = np.meshgrid(centres(28.5, 38.0, l0), centres(0.0, 0.15 + 0.5 * l0, l0), indexing="ij")
    sill = np.interp(px, [25.5, 28.5, 31.5], [0.0, 0.4, 0.0])
    wet = pz > sill
    top = np.isclose(pz, 0.15)
    pool = int((wet & ~top).sum()) + int((wet & top).sum()) // 2
    assert abs(n_fluid - (reservoir + pool)) <= 0.01 * (reservoir + pool), (n_fluid, reservoir, pool)
    volume = 15.5 * 0.75 + (38.0 - 31.5) * 0.15 + 0.5 * (31.5 - 30.375) * 0.15
    assert abs(n_fluid * l0**2 - volume) / volume < 0.002, n_fluid * l0**2 / volume  # whole layers: -1.8 %


def test_bend90_counts_at_paper_resolution():
    c, l0 = particle_counts("bend90.yaml")
    expected = centres(0, 2.39, l0).size * centres(0, 2.44, l0).size * centres(0, 0.58, l0).size
    assert abs(c["fluid"] - expected) <= 0.01 * expected
    assert abs(c["fluid"] - 2.39 * 2.44 * 0.58 / l0**3) / c["fluid"] < 0.01
    # walls surround the reservoir and the channel only: fewer than the fluid
    assert 0 < c["wall"] < c["fluid"]


def test_building3d_counts():
    counts, l0 = particle_counts("building3d.yaml")
    n_fluid = counts["fluid"]
    # the reservoir (6.75 m x 3.60 m x 0.40 m) less the sloping side strips (0.34 m wide,
    # 0.155 m high at the wall), plus the gate opening through the dam wall (0.8 x 1.0 m)
    x, y, z = np.meshgrid(centres(-7.55, -0.80, l0), centres(-1.8, 1.8, l0), centres(0.0, 0.40, l0), indexing="ij")
    strip = z < 0.155 * (1.0 - (1.8 - np.abs(y)) / 0.34)
    gate = centres(-0.80, 0.0, l0).size * centres(-0.5, 0.5, l0).size * centres(0.0, 0.40, l0).size
    expected = int((~strip).sum()) + gate  # the 0.02 m channel layer holds no centre at 0.05 m
    assert abs(n_fluid - expected) <= 0.01 * expected, (n_fluid, expected)
    volume = 6.75 * 3.6 * 0.4 - 2 * 6.75 * 0.5 * 0.34 * 0.155 + 0.8 * 1.0 * 0.4
    assert abs(n_fluid * l0**3 - volume) / volume < 0.03


def test_building3d_outlet_is_open():
    """No wall stands across the channel at its cut (x = 12 m): the flow leaves the domain
    there instead of reflecting back to the gauges (it did, from 19 s on, while the
    tank's end wall stood at the cut)."""
    cfg = resolve_file(CONFIGS / "building3d.yaml", ["numerics.l0=0.1"]).config
    parts = build_particles(cfg.scene, 0.1, cfg.numerics.wall_layers, cfg.numerics.dummy_layers)
    x, walls = parts.x, parts.type != 0
    x_out = cfg.scene.domain.max[0]
    across = walls & (x[:, 0] > x_out - 0.3) & (x[:, 0] < x_out + 0.3) & (x[:, 2] > 0.05) & (np.abs(x[:, 1]) < 1.0)
    assert not across.any(), x[across][:5]
    assert cfg.scene.domain.remove_outside


def test_buchner2d_counts_and_its_probe_on_the_wall_face():
    cfg = resolve_file(CONFIGS / "buchner2d.yaml").config
    l0 = cfg.numerics.l0
    particles = build_particles(cfg.scene, l0, cfg.numerics.wall_layers, cfg.numerics.dummy_layers)
    # the 1.2 m x 0.6 m column is 120 x 60 lattice spacings: exactly its volume
    assert particles.counts()["fluid"] == 120 * 60
    assert particles.counts()["fluid"] * l0**2 == pytest.approx(1.2 * 0.6, rel=1e-12)
    # the right wall's first layer is centred half a spacing behind the probe's face
    x, kind = particles.x, particles.type
    right_wall = x[(kind == 1) & (x[:, 0] > 3.0) & (np.abs(x[:, 1] - 0.16) < l0)]
    assert right_wall[:, 0].min() == pytest.approx(cfg.scene.probes[0].position[0] + 0.5 * l0, abs=1e-9)

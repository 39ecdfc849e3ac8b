"""The 1D shallow-water reference (report.shallow_water): Ritter's exact dry-bed dam break,
a lake at rest over the sill stays at rest, friction slows the front, and the channel
read from configs/cadam2d.yaml is the flume of its comments."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mpsframe.assembly.resolve import resolve_file
from mpsframe.report.shallow_water import ChannelProfile, profile_from_config, simulate

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
G = 9.81


def dam(length=20.0, x_gate=10.0, h0=0.5, dx=0.01, bed=None):
    x = (np.arange(int(round(length / dx))) + 0.5) * dx
    z = np.zeros_like(x) if bed is None else bed(x)
    return ChannelProfile(x=x, bed=z, depth=np.where(x < x_gate, h0, 0.0))


def ritter_depth(x, t, x_gate, h0):
    """Ritter (1892): h = (2 c0 - (x - x_gate)/t)^2 / (9 g) between -c0 t and 2 c0 t."""
    c0 = np.sqrt(G * h0)
    xi = (x - x_gate) / t
    return np.where(xi < -c0, h0, np.where(xi > 2 * c0, 0.0, (2 * c0 - xi) ** 2 / (9 * G)))


def test_ritter_dry_bed_dam_break():
    p = dam()
    t, h = simulate(p, G, 0.0, 1.0, list(p.x), sample_s=0.5)
    exact = ritter_depth(p.x, 1.0, 10.0, 0.5)
    err = np.abs(h[-1] - exact)
    assert err.mean() < 0.003 * 0.5, err.mean()  # mean error under 0.3 % of h0
    # where the depth passes the reports' arrival threshold (0.01 m), within 2 % of the
    # exact place (the first-order scheme smears the thinner tip: 11 % behind at 1e-4 m)
    front = p.x[np.flatnonzero(h[-1] > 0.01).max()] - 10.0
    exact_front = p.x[np.flatnonzero(exact > 0.01).max()] - 10.0
    assert abs(front / exact_front - 1.0) < 0.02, (front, exact_front)
    # mass is kept to round-off (walls at both ends, no outflow)
    assert abs(h[-1].sum() - h[0].sum()) < 1e-9 * h[0].sum()


def test_lake_at_rest_over_the_sill_stays_at_rest():
    sill = lambda x: np.clip(0.4 - np.abs(x - 10.0) * 0.4 / 3.0, 0.0, None)  # noqa: E731
    x = (np.arange(2000) + 0.5) * 0.01
    z = sill(x)
    p = ChannelProfile(x=x, bed=z, depth=np.maximum(0.3 - z, 0.0))  # the apex stands dry
    _, h = simulate(p, G, 0.0125, 2.0, list(x), sample_s=1.0)
    assert np.max(np.abs(h[-1] - h[0])) < 1e-12


def test_manning_friction_slows_the_front():
    p = dam()
    gauge = [13.0]  # 3 m downstream of the gate
    arrival = {}
    for n in (0.0, 0.0125, 0.03):
        t, h = simulate(p, G, n, 2.0, gauge)
        arrival[n] = t[np.argmax(h[:, 0] > 0.01)]
    assert arrival[0.0] < arrival[0.0125] < arrival[0.03], arrival


def test_cadam_channel_from_the_config():
    cfg = resolve_file(CONFIGS / "cadam2d.yaml").config
    p = profile_from_config(cfg, 0.05)
    assert p.x[0] == pytest.approx(0.025) and p.x[-1] == pytest.approx(37.975)
    at = lambda xq: int(np.argmin(np.abs(p.x - xq)))  # noqa: E731
    assert p.depth[at(10.0)] == pytest.approx(0.75)      # reservoir
    assert p.depth[at(20.0)] == 0.0                       # dry bed below the gate
    assert p.bed[at(28.5)] == pytest.approx(0.4, abs=0.01)  # sill apex
    assert p.depth[at(35.0)] == pytest.approx(0.15)      # pool
    assert p.depth[at(29.0)] == 0.0                       # the sill's lee above the pool


def test_refuses_a_3d_scene():
    cfg = resolve_file(CONFIGS / "building3d.yaml", ["numerics.l0=0.1"]).config
    with pytest.raises(ValueError, match="2D"):
        profile_from_config(cfg, 0.05)

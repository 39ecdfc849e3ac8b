"""Depth / level / speed estimators from particle snapshots, on lattices with known answers."""
import numpy as np
import pytest

from mpsframe.report.estimators import (centreline_profile, depth_at, estimate_l0, polyline_stations,
                                        surface_speed_map)

L0 = 0.02


def slab_3d(depth=0.2, bed=0.33):
    g = np.arange(0.0, 0.6, L0) + L0 / 2
    zf = bed + np.arange(round(depth / L0)) * L0 + L0 / 2
    zw = bed - np.arange(3) * L0 - L0 / 2
    f = np.stack(np.meshgrid(g, g, zf, indexing="ij"), -1).reshape(-1, 3)
    w = np.stack(np.meshgrid(g, g, zw, indexing="ij"), -1).reshape(-1, 3)
    return np.vstack([f, w]), np.r_[np.zeros(len(f), np.int8), np.ones(len(w), np.int8)]


def test_volume_estimator_recovers_depth_bed_and_level():
    x, typ = slab_3d()
    st = 0.2 + 0.2 * np.random.default_rng(1).random((20, 2))
    out = depth_at(x, typ, st, L0, 2 * L0)
    assert np.allclose(out["bed"], 0.33) and np.allclose(out["depth"], 0.2, atol=0.01)
    assert np.allclose(out["level"], 0.53, atol=0.01)
    q = depth_at(x, typ, st, L0, 2 * L0, estimator="quantile", quantile=1.0)
    assert np.allclose(q["level"], 0.53) and np.allclose(q["depth"], 0.2)


def test_one_splashing_particle_does_not_add_a_layer():
    x, typ = slab_3d()
    st = np.array([[0.3, 0.3]])
    base = depth_at(x, typ, st, L0, 2 * L0)["depth"][0]
    xs = np.vstack([x, [[0.3, 0.3, 0.9]]])
    ts = np.r_[typ, np.int8(0)]
    assert depth_at(xs, ts, st, L0, 2 * L0)["depth"][0] - base < 0.25 * L0


def test_2d_depth_dry_station_and_no_particles():
    g = np.arange(0.0, 1.0, L0) + L0 / 2
    f = np.stack(np.meshgrid(g[:25], np.arange(5) * L0 + L0 / 2, indexing="ij"), -1).reshape(-1, 2)
    w = np.column_stack([g, np.full_like(g, -L0 / 2)])
    x, typ = np.vstack([f, w]), np.r_[np.zeros(len(f), np.int8), np.ones(len(w), np.int8)]
    out = depth_at(x, typ, np.array([0.2, 0.8, 5.0]), L0, 2 * L0)
    assert out["depth"][0] == pytest.approx(0.1) and out["depth"][1] == 0.0 and out["bed"][1] == pytest.approx(0.0)
    assert np.isnan(out["depth"][2])
    assert estimate_l0(x, typ) == pytest.approx(L0)
    assert estimate_l0(x, typ, sample=7) == pytest.approx(L0)  # subsampled probes, full neighbour set


def test_polyline_stations_and_profile_along_an_l_bend():
    s, xy = polyline_stations([[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]], 0.1)
    assert len(s) == 16 and s[-1] == pytest.approx(1.5) and np.allclose(xy[-1], [1.0, 0.5])
    x, typ = slab_3d()
    prof = centreline_profile(x, typ, [[0.1, 0.3], [0.5, 0.3]], L0, 2 * L0, L0)
    assert np.allclose(prof["depth"], 0.2, atol=0.01) and prof["s"][-1] == pytest.approx(0.4)


def test_speed_map_averages_only_the_top_layer():
    x, typ = slab_3d(depth=0.1)
    v = np.zeros_like(x)
    top = (typ == 0) & (x[:, 2] > 0.33 + 0.1 - L0)
    v[top, 0] = 2.0  # surface particles move at 2 m/s, the rest are still
    xe, ye, grid = surface_speed_map(x, v, typ, [[0.0, 0.0], [0.6, 0.6]], 0.1, 0.5 * L0)
    assert grid.shape == (6, 6) and np.allclose(grid, 2.0)
    _, _, empty = surface_speed_map(x, v, typ, [[5.0, 5.0], [6.0, 6.0]], 0.5, L0)
    assert np.all(np.isnan(empty))

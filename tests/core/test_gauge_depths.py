"""Depth gauges (mpsframe.core.gauges.measure_depths): on a resting lattice of depth H the
volume-per-area estimator returns H exactly when the window half-width is a multiple of
l0, at gauges on and between lattice columns; one splashing particle adds at most
l0^D / w^(D-1); walls and dummies do not count."""
from __future__ import annotations

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.core.fields import FLUID, WALL
from mpsframe.core.gauges import measure_depths

L0 = H.L0


def _measure(x, ptype, gauges, w):
    out = np.full(len(gauges), np.nan)
    measure_depths(np.ascontiguousarray(x), ptype, np.ascontiguousarray(np.atleast_2d(gauges), dtype=np.float64), w, L0, out)
    return out


def _lattice(dim, layers):
    shape = (30, layers) if dim == 2 else (14, 14, layers)
    x, idx = H.block(shape)
    return x, np.zeros(x.shape[0], np.int8), shape


def _gauges(dim, shape):
    """Plan positions on a column, between two columns, and at arbitrary offsets, all
    at least 4 l0 inside the block."""
    span = np.asarray(shape[:-1]) * L0
    mid = np.round(span / 2 / L0) * L0  # a cell face: between columns
    pts = [mid, mid + 0.5 * L0, mid + 0.137 * L0, mid - 0.81 * L0, np.full(dim - 1, 4.5 * L0), span - 4.2 * L0]
    return np.array(pts).reshape(-1, dim - 1)


@pytest.mark.parametrize("k", [1, 2, 3])
@pytest.mark.parametrize("dim", [2, 3])
def test_resting_lattice_depth_exact(dim, k):
    layers = 9
    x, ptype, shape = _lattice(dim, layers)
    g = _gauges(dim, shape)
    h = _measure(x, ptype, g, k * L0)
    assert np.allclose(h, layers * L0, rtol=1e-9, atol=0), h
    # walls below the fluid (and their dummy layers) are not water
    xw, _ = H.block(shape[:-1] + (3,), origin=[0.0] * (dim - 1) + [-3 * L0])
    xa = np.vstack([x, xw])
    ta = np.r_[ptype, np.full(len(xw), WALL, np.int8)]
    assert np.allclose(_measure(xa, ta, g, k * L0), layers * L0, rtol=1e-9, atol=0)


@pytest.mark.parametrize("dim", [2, 3])
def test_not_a_multiple_of_l0_is_not_exact(dim):
    """The exactness really rests on w being a multiple of l0 (the assertion above can fail)."""
    x, ptype, shape = _lattice(dim, 9)
    g = _gauges(dim, shape)
    h = _measure(x, ptype, g, 1.3 * L0)
    assert np.abs(h / (9 * L0) - 1).max() > 1e-3


@pytest.mark.parametrize("k", [1, 2])
@pytest.mark.parametrize("dim", [2, 3])
def test_one_splashing_particle_bounded(dim, k):
    w = k * L0
    x, ptype, shape = _lattice(dim, 6)
    g = _gauges(dim, shape)
    base = _measure(x, ptype, g, w)
    bound = L0**dim / w ** (dim - 1)
    for offset in (0.0, 0.3 * L0, 0.5 * w, 0.999 * w, 1.5 * w):
        drop = np.r_[g[0] + offset, 1.0]  # 1 m above the gauge, shifted horizontally
        xa = np.vstack([x, drop])
        h = _measure(xa, np.r_[ptype, FLUID].astype(np.int8), g, w)
        extra = h - base
        assert np.all(extra >= -1e-15) and np.all(extra <= bound * (1 + 1e-12)), (offset, extra, bound)
        if offset == 0.0:
            assert extra[0] == pytest.approx(bound, rel=1e-12)  # the maximum, right above the gauge
        if offset >= w:
            assert extra[0] == 0.0
    # with the default window (2 l0) or wider, less than one layer: h never jumps by whole
    # layers; with w = l0 a single particle right above the gauge is worth a whole layer
    assert bound == pytest.approx(L0 / k ** (dim - 1), rel=1e-12)


def test_a_window_not_a_whole_number_of_l0_reads_a_layer_as_check_says():
    """What `check` prints for gauge_window 1.5 (geometry.lattice.window_sum_range:
    88.9-111.1 % per plan axis) is what the estimator reads of a resting 2D layer
    as the gauge moves between two columns; at 2 l0 it reads the layer exactly."""
    from mpsframe.core.gauges import measure_depths
    from mpsframe.geometry.lattice import window_sum_range

    l0, depth = 0.01, 0.2
    xs, zs = np.meshgrid((np.arange(100) + 0.5) * l0, (np.arange(20) + 0.5) * l0, indexing="ij")
    x = np.column_stack([xs.ravel(), zs.ravel()])
    ptype = np.zeros(len(x), np.int8)
    gauges = (0.5 + np.linspace(0.0, 1.0, 41) * l0).reshape(-1, 1)  # from a column to the next
    for window in (1.5, 2.0):
        out = np.zeros(len(gauges))
        measure_depths(x, ptype, gauges, window * l0, l0, out)
        lo, hi = window_sum_range(window)
        assert out.min() / depth == pytest.approx(lo, abs=2e-3) and out.max() / depth == pytest.approx(hi, abs=2e-3)
    assert (lo, hi) == pytest.approx((1.0, 1.0))

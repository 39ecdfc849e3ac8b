"""build_neighbour_list (cell-linked list, CSR) against scipy's cKDTree.query_pairs:
every pair within the radius, both orderings, no self pairs, no duplicates — for random,
clustered and coincident points in 2D and 3D."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from mpsframe.core.neighbours import build_neighbour_list, build_neighbour_rows, build_neighbour_rows_two_radii


def _pairs_from_csr(start, index):
    n = start.shape[0] - 1
    rows = np.repeat(np.arange(n), np.diff(start))
    return set(zip(rows.tolist(), index.tolist()))


def _reference_pairs(x, radius):
    """Ordered pairs (i, j), i != j, with |x_j - x_i|^2 < radius^2 (strict, as the docstring)."""
    tree = cKDTree(x)
    cand = tree.query_pairs(radius * (1 + 1e-9), output_type="ndarray")
    d2 = ((x[cand[:, 1]] - x[cand[:, 0]]) ** 2).sum(axis=1)
    cand = cand[d2 < radius * radius]
    return set(map(tuple, cand.tolist())) | set(map(tuple, cand[:, ::-1].tolist()))


def _check(x, radius):
    x = np.ascontiguousarray(x, dtype=np.float64)
    start, index = build_neighbour_list(x, radius)
    n = x.shape[0]
    assert start.dtype == np.int64 and index.dtype == np.int32
    assert start.shape == (n + 1,) and start[0] == 0 and start[-1] == index.shape[0]
    assert np.all(np.diff(start) >= 0)
    rows = np.repeat(np.arange(n), np.diff(start))
    assert not np.any(rows == index), "self pair"
    got = _pairs_from_csr(start, index)
    assert len(got) == index.shape[0], "duplicate pair in a row"
    ref = _reference_pairs(x, radius)
    assert got == ref, (len(got - ref), len(ref - got))
    assert all((j, i) in got for i, j in got)  # both orderings
    return got


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_points(dim, seed):
    rng = np.random.default_rng(seed)
    n = 600 if dim == 2 else 800
    x = rng.uniform(-0.3, 0.7, (n, dim)) * np.linspace(1.0, 0.5, dim)
    got = _check(x, 0.07)
    assert len(got) > n  # a meaningful number of pairs


@pytest.mark.parametrize("dim", [2, 3])
def test_clusters_and_coincident_points(dim):
    rng = np.random.default_rng(42)
    centres = rng.uniform(0, 1, (4, dim))
    parts = [c + rng.normal(0, 0.004, (120, dim)) for c in centres]
    x = np.vstack(parts + [np.tile(centres[0], (6, 1)),  # six identical points
                           np.tile(centres[1] + 0.01, (3, 1)),
                           rng.uniform(0, 1, (50, dim))])
    got = _check(x, 0.02)
    n_before = sum(len(p) for p in parts)
    same = list(range(n_before, n_before + 6))
    for i in same:
        for j in same:
            if i != j:
                assert (i, j) in got


@pytest.mark.parametrize("dim", [2, 3])
def test_degenerate_extents(dim):
    rng = np.random.default_rng(9)
    # all points on a line (zero extent in the other axes), a radius larger than the cloud,
    # a single point, and negative coordinates far from the origin
    line = np.zeros((200, dim))
    line[:, 0] = rng.uniform(0, 1, 200)
    _check(line, 0.013)
    _check(rng.uniform(0, 1, (40, dim)), 5.0)
    start, index = build_neighbour_list(np.zeros((1, dim)), 0.1)
    assert start.tolist() == [0, 0] and index.shape == (0,)
    _check(rng.uniform(-1000.3, -999.7, (300, dim)), 0.05)


def test_lattice_counts_exact():
    """On a lattice, neighbours within 2.1 l0 of an interior point: 12 in 2D, 32 in 3D."""
    l0 = 0.02
    for dim, count in ((2, 12), (3, 32)):
        k = 8
        grids = np.meshgrid(*[np.arange(k)] * dim, indexing="ij")
        idx = np.stack([g.ravel() for g in grids], axis=1)
        x = np.ascontiguousarray((idx + 0.5) * l0)
        start, index = build_neighbour_list(x, 2.1 * l0)
        interior = (np.minimum(idx, k - 1 - idx) >= 2).all(axis=1)
        assert np.all(np.diff(start)[interior] == count)
        _check(x, 2.1 * l0)


@pytest.mark.parametrize("dim", [2, 3])
def test_wanted_rows_only(dim):
    """build_neighbour_rows: the wanted rows equal the full list's rows (as sets, j over
    every particle), the others are empty."""
    rng = np.random.default_rng(11)
    x = rng.uniform(0, 1, (700, dim))
    wanted = rng.uniform(size=700) < 0.3
    full_start, full_index = build_neighbour_list(x, 0.09)
    start, index = build_neighbour_rows(x, 0.09, wanted)
    assert start[-1] == index.shape[0]
    for i in range(700):
        row = set(index[start[i]:start[i + 1]].tolist())
        if wanted[i]:
            assert row == set(full_index[full_start[i]:full_start[i + 1]].tolist())
        else:
            assert not row
    assert np.any(~wanted & (np.diff(full_start) > 0))  # some unwanted row would have had pairs


@pytest.mark.parametrize("dim", [2, 3])
def test_two_radii_give_the_searches_at_each_radius(dim):
    rng = np.random.default_rng(12)
    x = rng.uniform(0, 1, (900, dim))
    wanted = rng.uniform(size=900) < 0.5
    start, index, s2, i2 = build_neighbour_rows_two_radii(x, 0.12, 0.07, wanted)
    far_s, far_i = build_neighbour_rows(x, 0.12, wanted)
    ref_s, ref_i = build_neighbour_rows(x, 0.07, wanted)
    assert np.array_equal(start, far_s) and np.array_equal(index, far_i)
    assert _pairs_from_csr(s2, i2) == _pairs_from_csr(ref_s, ref_i)
    assert i2.shape[0] < index.shape[0]
    # each near row keeps the order of its full row
    for i in np.flatnonzero(wanted):
        row = index[start[i]:start[i + 1]].tolist()
        near = i2[s2[i]:s2[i + 1]].tolist()
        assert near == [j for j in row if j in set(near)]

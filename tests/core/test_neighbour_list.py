"""build_neighbour_list (cell-linked list, CSR) against scipy's cKDTree.query_pairs:
every pair within the radius, both orderings, no self pairs, no duplicates — for random,
clustered and coincident points in 2D and 3D."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from mpsframe.core.neighbours import (build_neighbour_list, build_neighbour_rows, build_neighbour_rows_two_radii,
                                      build_skinned_rows)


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


@pytest.mark.parametrize("dim", [2, 3])
def test_skinned_rows_widen_each_pair_by_its_two_skins(dim):
    """build_skinned_rows: j is in row i exactly where |x_j - x_i| < radius + s_i + s_j
    (and likewise for the near radius), against a brute-force distance matrix."""
    rng = np.random.default_rng(13)
    n = 500
    x = rng.uniform(0, 1, (n, dim))
    skin = np.where(rng.uniform(size=n) < 0.2, rng.uniform(0, 0.03, n), 0.0)
    wanted = rng.uniform(size=n) < 0.6
    radius, near = 0.08, 0.05
    start, index, s2, i2 = build_skinned_rows(x, radius, near, wanted, skin, radius + 2 * skin.max())
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    widened = skin[:, None] + skin[None, :]
    for rad, (st, ix) in ((radius, (start, index)), (near, (s2, i2))):
        ref = {(i, j) for i, j in zip(*np.nonzero(r < rad + widened)) if wanted[i]}
        assert _pairs_from_csr(st, ix) == ref
    # the skins matter: more pairs than at the bare radius, fewer than with every skin the largest
    bare = _pairs_from_csr(*build_neighbour_rows(x, radius, wanted))
    widest = _pairs_from_csr(*build_neighbour_rows(x, radius + 2 * skin.max(), wanted))
    assert len(bare) < index.shape[0] < len(widest)


@pytest.mark.parametrize("dim", [2, 3])
def test_skinned_rows_keep_the_order_of_the_widest_list(dim):
    """With the same reach the list with per-particle skins (up to the whole common skin
    of a pair, the widening cut at the reach) is the list with the common skin, less some
    pairs, each row in the same order: sums over its pairs within a radius are the same
    to the bit."""
    rng = np.random.default_rng(14)
    n = 700
    x = rng.uniform(0, 1, (n, dim))
    common = 0.02
    skin = rng.uniform(0, common, n) ** 2 / common  # mostly small, some up to the common skin
    wanted = np.ones(n, dtype=bool)
    reach = 0.07 + common
    start, index, _, _ = build_skinned_rows(x, 0.07, 0.0, wanted, skin, reach)
    w_start, w_index, _, _ = build_skinned_rows(x, 0.07, 0.0, wanted, np.full(n, 0.5 * common), reach)
    assert index.shape[0] < w_index.shape[0]
    r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    ref = set(zip(*np.nonzero(r < np.minimum(0.07 + skin[:, None] + skin[None, :], reach))))
    assert _pairs_from_csr(start, index) == ref
    for i in range(n):
        row = index[start[i]:start[i + 1]].tolist()
        wide = w_index[w_start[i]:w_start[i + 1]].tolist()
        assert row == [j for j in wide if j in set(row)]

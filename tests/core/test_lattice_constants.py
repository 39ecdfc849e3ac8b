"""Reference constants of the lattice (mpsframe.core.lattice) against hand sums:
n0 (eq. 5), lambda (eq. 7) and the flat-surface asymmetry |F|0 (eq. 15)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.core.lattice import laplacian_lambda, number_density0, stencil_offsets, surface_asymmetry0
from mpsframe.core.operators import compute_asymmetry

L0 = H.L0


def w_eq3(r, re):
    """The paper's singularity-free kernel, eq. (3), written out independently."""
    return re / (0.85 * r + 0.15 * re) - 1.0 if r < re else 0.0


def test_n0_2d_singularity_free_hand_sum():
    re = 2.1 * L0
    w = H.weight_of("singularity_free")
    # 4 neighbours at l0, 4 at sqrt(2) l0, 4 at 2 l0; sqrt(5) l0 = 2.236 l0 is outside
    hand = 4 * w_eq3(L0, re) + 4 * w_eq3(math.sqrt(2) * L0, re) + 4 * w_eq3(2 * L0, re)
    assert number_density0(2, L0, re, w) == pytest.approx(hand, rel=1e-13)
    assert hand == pytest.approx(4 * (2.1 / 1.165 - 1) + 4 * (2.1 / (0.85 * math.sqrt(2) + 0.315) - 1) + 4 * (2.1 / 2.015 - 1), rel=1e-13)


@pytest.mark.parametrize("dim, re, count", [(2, 2.1, 12), (3, 2.1, 32), (2, 4.0, 44), (3, 3.1, 122)])
def test_stencil_offsets_count(dim, re, count):
    # 3D at 2.1: 6 at l0, 12 at sqrt2, 8 at sqrt3, 6 at 2
    off = stencil_offsets(dim, L0, re * L0)
    assert off.shape == (count, dim)
    assert len(H.lattice_offsets(dim, re)) == count
    assert np.allclose(np.sort(np.linalg.norm(off, axis=1)), np.sort(np.linalg.norm(H.lattice_offsets(dim, re), axis=1)) * L0)


@pytest.mark.parametrize("dim", [2, 3])
def test_lambda_eq7_hand_sum(dim):
    re_l0 = H.RE_LAP[dim]
    re = re_l0 * L0
    w = H.weight_of("singularity_free")
    r = np.linalg.norm(H.lattice_offsets(dim, re_l0), axis=1) * L0
    ws = np.array([w_eq3(s, re) for s in r])
    lam = float((r**2 * ws).sum() / ws.sum())
    assert laplacian_lambda(dim, L0, re, w) == pytest.approx(lam, rel=1e-12)
    assert number_density0(dim, L0, re, w) == pytest.approx(ws.sum(), rel=1e-12)
    # lambda has units of m^2 and scales with l0^2; n0 is scale-free
    assert laplacian_lambda(dim, L0 / 2, re / 2, w) == pytest.approx(lam / 4, rel=1e-12)
    assert number_density0(dim, L0 / 2, re / 2, w) == pytest.approx(ws.sum(), rel=1e-12)


def test_surface_asymmetry0_2d_hand_value():
    re = 2.1 * L0
    w = H.weight_of("singularity_free")
    n0 = number_density0(2, L0, re, w)
    # below a flat-surface particle: (0,-1); (+-1,-1); (0,-2); the z=0 row cancels
    fz = w_eq3(L0, re) + 2 * w_eq3(math.sqrt(2) * L0, re) / math.sqrt(2) + w_eq3(2 * L0, re)
    assert surface_asymmetry0(2, L0, re, w, n0) == pytest.approx(2 / n0 * fz, rel=1e-12)  # F is dimensionless


@pytest.mark.parametrize("kernel", H.names("kernel"))
@pytest.mark.parametrize("dim", [2, 3])
def test_surface_asymmetry0_positive_and_matches_block_surface(kernel, dim):
    """|F|0 > 0, and compute_asymmetry at the middle of the top layer of a resting block
    gives exactly F = (0, ..., |F|0) (pointing out of the fluid)."""
    ctx = H.make_context(dim, kernel)
    f0 = surface_asymmetry0(dim, L0, ctx.re_n, ctx.kernel, ctx.n0)
    assert f0 > 0 and math.isfinite(f0)
    shape = (9, 5) if dim == 2 else (7, 7, 5)
    x, idx = H.block(shape)
    nb = H.neighbours(x, ctx.re_n * (1 + 1e-9))
    f = np.zeros_like(x)
    compute_asymmetry(x, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_n, dim / ctx.n0, f)
    target = np.array(shape) // 2
    target[-1] = shape[-1] - 1
    i = np.flatnonzero((idx == target).all(axis=1))[0]
    assert f[i, -1] == pytest.approx(f0, rel=1e-12)
    assert np.abs(f[i, :-1]).max() <= 1e-9 * f0
    centre = np.flatnonzero((idx == np.array(shape) // 2).all(axis=1))[0]
    assert np.abs(f[centre]).max() <= 1e-9 * f0  # symmetric neighbourhood: F = 0

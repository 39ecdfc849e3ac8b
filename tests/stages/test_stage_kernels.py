"""Properties every registered kernel stage must have (parametrised over the registry,
so a newly registered kernel is tested automatically): compact support, positive and
non-increasing inside it, finite at r -> 0, and usable by the compiled operators through
the first-class signature ``KERNEL_SIGNATURE``."""
from __future__ import annotations

import math

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.core.lattice import number_density0
from mpsframe.core.kernels import PLUGIN, kernel_id_of
from mpsframe.core.operators import compute_number_density

KERNELS = H.names("kernel")
RADII = [0.05, 2.1 * H.L0, 4.0 * H.L0, 1.0, 7.5]


@pytest.fixture(scope="module", params=KERNELS)
def kernel(request):
    return request.param, H.weight_of(request.param)


@pytest.mark.parametrize("re", RADII)
def test_zero_at_and_beyond_support(kernel, re):
    _, w = kernel
    assert w(re, re) == 0.0
    for r in (re * (1 + 1e-12), 1.0001 * re, 2 * re, 10 * re, 1e6 * re):
        assert w(r, re) == 0.0, r


@pytest.mark.parametrize("re", RADII)
def test_positive_and_non_increasing_inside(kernel, re):
    _, w = kernel
    r = np.linspace(0.0, re, 4001)[1:-1]
    vals = np.array([w(float(s), re) for s in r])
    assert np.all(np.isfinite(vals))
    assert np.all(vals > 0.0), r[vals <= 0][:5]
    assert np.all(np.diff(vals) <= 0.0), r[1:][np.diff(vals) > 0][:5]
    # just inside the support it is still positive (no premature cut-off)
    assert w(re * (1 - 1e-6), re) > 0.0


@pytest.mark.parametrize("re", RADII)
def test_finite_at_small_distance(kernel, re):
    _, w = kernel
    small = [w(s * re, re) for s in (0.0, 1e-300, 1e-12, 1e-6, 1e-3)]
    assert all(math.isfinite(v) and v > 0 for v in small), small
    # still non-increasing down to r = 0 (a clamp may make it flat, never decreasing)
    assert all(a >= b for a, b in zip(small, small[1:])), small
    assert small[-1] >= w(0.1 * re, re)


@pytest.mark.parametrize("dim", [2, 3])
def test_first_class_call_from_compiled_operator(kernel, dim):
    """compute_number_density (compiled with the WEIGHT first-class argument type) accepts
    the kernel and gives n0 for an interior particle; n0 itself goes through another
    compiled path (core.lattice._sums), and both equal a plain Python sum of W."""
    name, w = kernel
    re = H.RE_N * H.L0
    shape = (9, 9) if dim == 2 else (7, 7, 7)
    x, idx = H.block(shape)
    nb = H.neighbours(x, re * (1 + 1e-9))
    n = np.zeros(x.shape[0])
    compute_number_density(x, nb.start, nb.index, kernel_id_of(w), w, re, n)
    # a plugin's kernel takes the indirect call; a built-in one the inlined call
    n_indirect = np.zeros(x.shape[0])
    compute_number_density(x, nb.start, nb.index, PLUGIN, w, re, n_indirect)
    assert np.array_equal(n, n_indirect)
    centre = np.flatnonzero((idx == np.asarray(shape) // 2).all(axis=1))[0]
    hand = sum(w(float(np.linalg.norm(k)) * H.L0, re) for k in H.lattice_offsets(dim, H.RE_N))
    n0 = number_density0(dim, H.L0, re, w)
    assert n[centre] == pytest.approx(hand, rel=1e-12)
    assert n0 == pytest.approx(hand, rel=1e-12)
    # and the corner particle sees fewer neighbours: the compiled call really used W
    assert n[0] < 0.5 * n[centre]

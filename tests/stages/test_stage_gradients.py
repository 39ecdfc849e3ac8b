"""Pressure-gradient stages on a resting lattice with a linear pressure p = p0 + a.x.

What each form guarantees, and what is asserted:
- every registered gradient: exact (1e-9 relative) at interior particles, whose stencil
  at re_grad is complete and symmetric (with re_grad = 2.4 l0 != re_n, so the n0 of the
  wrong radius would show);
- ``corrected`` with ``reference: self``: exact also on the one-sided stencils of the
  block's boundary layers (top, sides, edges) — everywhere the normalised moment matrix
  is invertible (det > min_determinant; computed independently here);
- ``corrected`` with ``reference: min`` (the default): exact on the top layer for a
  hydrostatic pressure (there P_i is its neighbourhood's minimum, so P_ref = P_i);
- ``conservative``: pairwise antisymmetric, so the gradients of a block without walls
  sum to zero for any pressure field (momentum conservation of eq. 4).
The conservative and Koshizuka forms are not exact on one-sided stencils (not asserted).
"""
from __future__ import annotations

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.stages.registry import REGISTRIES

GRADIENTS = H.names("gradient")
DIMS = [2, 3]


def _slope(dim):
    return np.array([300.0, -9800.0]) if dim == 2 else np.array([300.0, -200.0, -9800.0])


def _run(name, dim, p_of_x, params=None, kernel=H.DEFAULT_KERNEL, shape=None, re_grad=H.RE_GRAD):
    ctx = H.make_context(dim, kernel, re_grad=re_grad)
    shape = H.SHAPE[dim] if shape is None else shape
    x, idx = H.block(shape)
    nb = H.neighbours(x, H.max_radius(ctx))
    cls = REGISTRIES["gradient"].get(name)
    stage = cls(cls.Params(**(params or {})))
    st = H.state_of(x, fields=set(stage.fields_read()) | set(stage.writes) | {"grad_p"})
    st["p"][:] = p_of_x(x)
    assert st["p"].min() > 0
    stage.build(ctx)(st, nb, H.DT)
    return ctx, shape, x, idx, st["grad_p"].copy()


@pytest.mark.parametrize("kernel", H.names("kernel"))
@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("name", GRADIENTS)
def test_linear_pressure_exact_in_interior(name, dim, kernel):
    a = _slope(dim)
    p0 = 1e4 + np.abs(a).sum() * 1.0  # p > 0 on the whole block (< 1 m across)
    # re_grad differs from re_n, so a stage normalising by n0 instead of n0_grad fails
    ctx, shape, x, idx, grad = _run(name, dim, lambda x: p0 + x @ a, kernel=kernel, re_grad=2.4)
    assert ctx.n0_grad != pytest.approx(ctx.n0, rel=1e-3)
    interior = H.layers_inside(idx, shape) >= H.layers_for(2.4)
    assert interior.sum() > 10
    err = np.linalg.norm(grad[interior] - a, axis=1).max() / np.linalg.norm(a)
    assert err < 1e-9, err
    # a uniform pressure has no gradient in the interior
    _, _, _, _, grad0 = _run(name, dim, lambda x: np.full(x.shape[0], p0), kernel=kernel, re_grad=2.4)
    assert np.abs(grad0[interior]).max() < 1e-9 * np.linalg.norm(a)


def _normalised_moment_det(ctx, x):
    """det of D/n0 sum_j r_ij r_ij^T / |r_ij|^2 W over the neighbours in the block."""
    dets = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        d = x - x[i]
        r = np.linalg.norm(d, axis=1)
        m = (r > 0) & (r < ctx.re_grad)
        w = np.array([ctx.kernel(float(s), ctx.re_grad) for s in r[m]]) / r[m] ** 2
        M = ctx.dim / ctx.n0_grad * np.einsum("k,ka,kb->ab", w, d[m], d[m])
        dets[i] = np.linalg.det(M)
    return dets


@pytest.mark.parametrize("dim", DIMS)
def test_corrected_self_exact_on_one_sided_stencils(dim):
    assert "corrected" in GRADIENTS, "the built-in gradient 'corrected' is not registered"
    a = _slope(dim)
    shape = (10, 8) if dim == 2 else (7, 7, 6)
    ctx, shape, x, idx, grad = _run("corrected", dim, lambda x: 2e4 + x @ a, params={"reference": "self"}, shape=shape)
    boundary = H.layers_inside(idx, shape) == 0
    top = H.depth_below_top(idx, shape) == 0
    dets = _normalised_moment_det(ctx, x)
    min_det = REGISTRIES["gradient"].get("corrected").Params().min_determinant
    corrected = dets > min_det * (1 + 1e-9)
    # the whole top layer and nearly all the boundary layer are corrected; only the
    # 8 corners of a 3D block fall below the default min_determinant (det 0.038 < 0.05)
    assert corrected[top & (np.minimum(idx[:, :-1], np.asarray(shape[:-1]) - 1 - idx[:, :-1]).min(axis=1) > 0)].all()
    assert corrected[boundary].sum() >= boundary.sum() - (0 if dim == 2 else 8)
    err = np.linalg.norm(grad - a, axis=1) / np.linalg.norm(a)
    assert err[boundary & corrected].max() < 1e-6, err[boundary & corrected].max()
    assert err[top & corrected].max() < 1e-6


@pytest.mark.parametrize("dim", DIMS)
def test_corrected_min_exact_on_top_layer_for_hydrostatic_pressure(dim):
    assert "corrected" in GRADIENTS, "the built-in gradient 'corrected' is not registered"
    rho_g = H.RHO * 9.8
    shape = (10, 8) if dim == 2 else (7, 7, 6)
    height = shape[-1] * H.L0
    ctx, shape, x, idx, grad = _run("corrected", dim, lambda x: 100.0 + rho_g * (height - x[:, -1]), shape=shape)
    a = np.zeros(dim)
    a[-1] = -rho_g
    top = H.depth_below_top(idx, shape) == 0
    lateral = np.minimum(idx[:, :-1], np.asarray(shape[:-1]) - 1 - idx[:, :-1]).min(axis=1)
    err = np.linalg.norm(grad - a, axis=1) / rho_g
    assert err[top & (lateral >= 1)].max() < 1e-6
    interior = H.layers_inside(idx, shape) >= H.layers_for(H.RE_GRAD)
    assert err[interior].max() < 1e-9


@pytest.mark.parametrize("dim", DIMS)
def test_conservative_gradient_conserves_momentum(dim):
    assert "conservative" in GRADIENTS, "the built-in gradient 'conservative' is not registered"
    rng = np.random.default_rng(3)
    shape = (10, 9) if dim == 2 else (6, 6, 6)
    ctx, shape, x, idx, grad = _run("conservative", dim, lambda x: 1e3 + rng.uniform(0, 1e4, x.shape[0]), shape=shape)
    total = grad.sum(axis=0)
    scale = np.abs(grad).sum(axis=0)
    assert np.abs(total).max() < 1e-12 * scale.max()
    assert np.abs(grad).max() > 0

"""Free-surface detectors (every registered one) on a resting block of fluid in free space:
its boundary layers (top, sides, bottom: all free surfaces without walls) are marked and
no particle two or more layers inside is.  Plus the point of the asymmetry test (eq. 15-16):
a single vacancy inside the fluid is not a free surface, though it lowers n below 0.97 n0."""
from __future__ import annotations

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.core.fields import DUMMY
from mpsframe.core.operators import compute_number_density
from mpsframe.stages.registry import REGISTRIES

DETECTORS = H.names("free_surface")


def _detect(name, ctx, x, ptype=None, params=None):
    cls = REGISTRIES["free_surface"].get(name)
    stage = cls(cls.Params(**(params or {})))
    nb = H.neighbours(x, H.max_radius(ctx))
    st = H.state_of(x, ptype=ptype, fields=set(stage.fields_read()) | set(stage.writes) | {"n", "surface"})
    compute_number_density(x, nb.start, nb.index, ctx.kernel_id, ctx.kernel, ctx.re_n, st["n"])
    st["surface"][:] = np.arange(x.shape[0]) % 2 == 0  # garbage: every entry must be written
    stage.build(ctx)(st, nb)
    return st


@pytest.mark.parametrize("kernel", H.names("kernel"))
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", DETECTORS)
def test_resting_block_boundary_marked_interior_not(name, dim, kernel):
    ctx = H.make_context(dim, kernel, re_grad=2.4)  # distinct radii: only re_n may matter
    shape = H.SHAPE[dim]
    x, idx = H.block(shape)
    st = _detect(name, ctx, x)
    inside = H.layers_inside(idx, shape)
    surface = st["surface"]
    assert surface.dtype == np.bool_
    assert surface[inside == 0].all(), np.argwhere(~surface & (inside == 0))[:5]
    assert not surface[inside >= 2].any(), idx[surface & (inside >= 2)][:5]
    assert surface[H.depth_below_top(idx, shape) == 0].all()


@pytest.mark.parametrize("name", DETECTORS)
def test_dummy_particles_never_surface(name):
    ctx = H.make_context(2)
    x, idx = H.block((12, 12))
    ptype = np.zeros(x.shape[0], np.int8)
    ptype[idx[:, 1] == 11] = DUMMY  # a row of dummies on top: low n, still not surface
    st = _detect(name, ctx, x, ptype=ptype)
    assert not st["surface"][ptype == DUMMY].any()
    assert st["surface"][(ptype == 0) & (idx[:, 0] == 0)].all()


@pytest.mark.parametrize("dim", [2, 3])
def test_asymmetry_ignores_an_interior_vacancy(dim):
    """Neighbours of one missing particle have n = n0 - W(l0) (0.84 n0 in 2D, in the band
    0.8 - 0.97 of eq. 16) but a small |F|: the asymmetry test keeps them interior, the
    number-density test (eq. 14, beta = 0.97) marks them."""
    ctx = H.make_context(dim)
    shape = (13, 13) if dim == 2 else (9, 9, 9)
    x, idx = H.block(shape)
    centre = (idx == np.asarray(shape) // 2).all(axis=1)
    x, idx = np.ascontiguousarray(x[~centre]), idx[~centre]
    near = np.abs(idx - np.asarray(shape) // 2).sum(axis=1) == 1  # the 2D face neighbours of the hole
    deep = H.layers_inside(idx, shape) >= 2
    if "asymmetry" in DETECTORS:
        st = _detect("asymmetry", ctx, x)
        band = st["n"][near] / ctx.n0
        assert np.all((band > 0.8) & (band < 0.97)), band
        assert not st["surface"][deep].any()
    if "number_density" in DETECTORS:
        st = _detect("number_density", ctx, x)
        assert st["surface"][near].all()

"""The log-law wall shear stress (core.wall_friction): the friction velocity obeys the
law it is built from (smooth, rough, viscous sublayer), and applied to a block sliding
over a bed it slows exactly the first fluid layer, tangentially, by the implicit factor
of the module docstring, and nothing else."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mpsframe.core.neighbours import build_neighbour_list
from mpsframe.core.wall_friction import KAPPA, apply_wall_friction, friction_velocity

NU = 1.0e-6
L0 = 0.005


def test_smooth_wall_log_law():
    u, y = 1.5, 0.5 * L0
    ut = friction_velocity(u, y, 0.0, NU)
    y_plus = y * ut / NU
    assert y_plus > 30  # in the log region, so the log law and not the laminar one applies
    assert u / ut == pytest.approx(math.log(9.0 * y_plus) / KAPPA, rel=1e-8)
    assert 17 < u / ut < 20  # u+ = 2.44 ln(y+) + 5.4 = 18.3 at y+ = 200


def test_rough_wall_tends_to_the_fully_rough_law():
    u, y, ks = 1.0, 0.01, 1e-3
    ut = friction_velocity(u, y, ks, NU)
    assert u / ut == pytest.approx(math.log(y / (ks / 30 + NU / (9 * ut))) / KAPPA, rel=1e-8)
    assert u / ut == pytest.approx(math.log(30 * y / ks) / KAPPA, rel=0.02)
    assert ut > friction_velocity(u, y, 0.0, NU)  # roughness raises the stress


def test_viscous_sublayer_is_laminar():
    u, y = 1e-4, 1e-3
    assert friction_velocity(u, y, 0.0, NU) == pytest.approx(math.sqrt(NU * u / y), rel=1e-12)
    assert friction_velocity(0.0, y, 0.0, NU) == 0.0


def _block_on_bed(dim, u, w):
    """Fluid 6 layers deep (4 wide) over 3 wall layers with normal +y; velocity (u, w)."""
    nx, ny, nz = 4, 6, (4 if dim == 3 else 1)
    pts, types, depth = [], [], []
    for j in range(-3, ny):
        for i in range(nx):
            for k in range(nz):
                p = [(i + 0.5) * L0, (j + 0.5) * L0] + ([(k + 0.5) * L0] if dim == 3 else [])
                pts.append(p)
                types.append(0 if j >= 0 else 1)
                depth.append(0.0 if j >= 0 else -(j + 0.5) * L0)
    x = np.array(pts)
    ptype = np.array(types, np.int8)
    normal = np.zeros_like(x)
    normal[ptype != 0, 1] = 1.0
    v = np.zeros_like(x)
    v[ptype == 0, 0] = u
    v[ptype == 0, 1] = w
    return x, v, ptype, normal, np.array(depth)


@pytest.mark.parametrize("dim", [2, 3])
def test_first_layer_slowed_tangentially_by_the_implicit_factor(dim):
    u, w, dt, ks = 1.2, -0.05, 0.002, 3e-4
    x, v, ptype, normal, depth = _block_on_bed(dim, u, w)
    start, index = build_neighbour_list(x, 3.1 * L0)
    v0 = v.copy()
    apply_wall_friction(x, v, ptype, normal, depth, start, index, L0, ks, NU, dt)
    first = (ptype == 0) & (x[:, 1] < L0)
    rest = ~first
    ut = friction_velocity(u, 0.5 * L0, ks, NU)
    expected = u / (1 + dt * ut * ut / (u * L0))
    assert np.allclose(v[first, 0], expected, rtol=1e-12)
    assert expected < u * 0.999  # a real deceleration: about u_tau^2 / l0 * dt
    assert np.all(v[first, 1] == w)  # the normal component is the pressure's business
    assert np.array_equal(v[rest], v0[rest])


def test_never_reverses_and_rest_stays_at_rest():
    x, v, ptype, normal, depth = _block_on_bed(2, 2.0, 0.0)
    start, index = build_neighbour_list(x, 3.1 * L0)
    apply_wall_friction(x, v, ptype, normal, depth, start, index, L0, 0.01, NU, 10.0)  # absurd dt
    assert np.all(v[ptype == 0, 0] > 0)
    x, v, ptype, normal, depth = _block_on_bed(2, 0.0, 0.0)
    apply_wall_friction(x, v, ptype, normal, depth, start, index, L0, 0.01, NU, 0.002)
    assert np.all(v == 0.0)

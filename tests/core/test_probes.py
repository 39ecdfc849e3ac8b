"""Pressure probes (mpsframe.core.probes.measure_pressures): in water at rest with the
hydrostatic pressure on its particles, a probe reads rho g (depth of its point) exactly,
wherever it stands, in 2D and 3D, on a wall face beside the fluid too; a probe in the air
reads 0; walls and particles beyond the radius do not count."""
from __future__ import annotations

import numpy as np
import pytest

import lattice_helpers as H
from mpsframe.core.fields import FLUID, WALL
from mpsframe.core.probes import measure_pressures

L0 = H.L0
RHO, G = 1000.0, 9.81


def _resting_block(shape):
    """A block of fluid on the lattice with the hydrostatic pressure of a surface at its
    top particles' centres (Pa), and that surface's height (m)."""
    x, _ = H.block(shape)
    top = x[:, -1].max()
    p = RHO * G * (top - x[:, -1])
    return np.ascontiguousarray(x), p, np.full(len(x), FLUID, np.int8), top


def _read(x, p, ptype, points, radius=2 * L0):
    dim = x.shape[1]
    g = np.zeros(dim)
    g[-1] = -G
    out = np.full(len(points), -99.0)
    measure_pressures(x, p, ptype, np.ascontiguousarray(points, dtype=np.float64), radius, RHO, g, out)
    return out


@pytest.mark.parametrize("dim", [2, 3])
def test_a_probe_in_water_at_rest_reads_the_hydrostatic_pressure_of_its_point(dim):
    shape = (20, 16) if dim == 2 else (10, 10, 16)
    x, p, ptype, top = _resting_block(shape)
    lo, hi = x.min(axis=0), x.max(axis=0)
    centre = 0.5 * (lo + hi)
    points = []
    for z in (lo[-1] + 0.013, 0.5 * (lo[-1] + top) + 0.0071, top - 3.3 * L0):
        inner = centre.copy()
        inner[-1] = z
        face = inner.copy()
        face[0] = lo[0] - 0.5 * L0  # on a wall's face, the fluid on one side only
        points += [inner, face]
    expected = [RHO * G * (top - pt[-1]) for pt in points]
    np.testing.assert_allclose(_read(x, p, ptype, np.array(points)), expected, rtol=1e-9)


def test_a_probe_in_the_air_or_far_from_the_fluid_reads_zero():
    x, p, ptype, top = _resting_block((20, 16))
    centre_x = 0.5 * (x[:, 0].min() + x[:, 0].max())
    points = [[centre_x, top + 0.5 * L0], [centre_x, top + 3 * L0]]
    got = _read(x, p, ptype, points)
    assert got[1] == 0.0  # no fluid within the radius: air
    assert got[0] == 0.0  # fluid within the radius, carried above its surface: air too


def test_walls_and_particles_beyond_the_radius_do_not_count():
    x, p, ptype, top = _resting_block((20, 16))
    point = np.array([[x[:, 0].mean(), x[:, 1].mean()]])
    reference = _read(x, p, ptype, point)
    far = np.linalg.norm(x - point, axis=1) >= 2 * L0
    p_changed = p.copy()
    p_changed[far] = 1e9  # beyond the radius: ignored
    walls = ptype.copy()
    near = ~far
    walls[np.flatnonzero(near)[0]] = WALL  # one of the near ones becomes a wall: it leaves the mean
    assert _read(x, p_changed, ptype, point) == pytest.approx(reference[0], rel=1e-12)
    p_wall = p_changed.copy()
    p_wall[np.flatnonzero(near)[0]] = 1e9
    assert _read(x, p_wall, walls, point) == pytest.approx(reference[0], rel=1e-9)

"""The buffer behind an inflow face (mpsframe/geometry/inflow.py): whole lattice layers
of the face's cross-section outside the solids, standing where the volume entered puts
them, with no fluid filled where they stand; with entry 'critical' the rows the
critical depth of the rate fills, or the water standing just downstream if it is
deeper, and a piston that moves at the rate over their area."""
from __future__ import annotations

import numpy as np
import pytest

import inflow_scenes
from mpsframe.config.models import Config, FluidBox
from mpsframe.geometry.inflow import build_inflow_buffers, travelled_by
from mpsframe.geometry.lattice import WALL, build_particles

trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2.0 has it as trapz only

L0 = 0.02


def _scene(dim=2, **kw):
    return Config.model_validate(inflow_scenes.channel(dim, L0, **kw)).scene


@pytest.mark.parametrize("dim, per_layer", [(2, 5), (3, 50)])
def test_the_buffer_is_whole_layers_of_the_face(dim, per_layer):
    # 0.1 m deep (and 0.2 m wide) at l0 = 0.02 m: 5 (x 10) lattice centres a layer
    (b,) = build_inflow_buffers(_scene(dim), L0, wall_layers=2, dummy_layers=1)
    assert b.per_layer == per_layer and b.layers == 3
    assert b.area == pytest.approx(per_layer * L0 ** (dim - 1))
    x, ptype, depth = b.particles(0.0)
    s = np.unique(np.round(x[:, 0] / L0, 9))
    np.testing.assert_allclose(s, [-2.5, -1.5, -0.5])  # l0/2, 3 l0/2, 5 l0/2 behind the face at x = 0
    assert list(np.unique(depth[ptype == WALL] / L0)) == [0.5, 1.5]  # two wall layers, then a dummy one
    assert (ptype != WALL).sum() == per_layer


def test_the_layers_move_with_the_volume_entered_and_wrap_at_the_face():
    (b,) = build_inflow_buffers(_scene(), L0, wall_layers=2, dummy_layers=0)
    for travelled, front in ((0.0, -0.5), (0.004, -0.3), (0.0099, -0.005), (0.0101, -0.995), (0.046, -0.2)):
        assert b.front(travelled) / L0 == pytest.approx(front, abs=1e-6)
        x, _, _ = b.particles(travelled)
        assert x[:, 0].max() < 0.0 <= x[:, 0].max() + L0  # the front layer stands within l0 behind the face
    assert b.wraps(0.0, 0.0099) == 0 and b.wraps(0.0099, 0.0101) == 1 and b.wraps(0.0, 0.071) == 4


def test_a_solid_across_the_face_takes_its_points_out():
    scene = _scene()
    scene.solids.append(type(scene.solids[0])(type="box", min=[-1.0, 0.06], max=[0.5, 0.2]))  # a lid at z = 0.06 m
    (b,) = build_inflow_buffers(scene, L0, wall_layers=2, dummy_layers=0)
    assert b.per_layer == 3  # the centres at z = 0.01, 0.03, 0.05 m


def test_no_fluid_is_filled_where_the_buffer_stands():
    scene = _scene()
    scene.fluid = [FluidBox(min=[-2 * L0, 0.0], max=[0.3, 0.1])]  # over the buffer's two layers
    p = build_particles(scene, L0, 2, 0)
    fluid = p.type == 0
    assert p.x[fluid, 0].min() > 0.0  # none behind the face, where the buffer is
    assert fluid.sum() == 15 * 5  # 0 < x < 0.3 m, 0.1 m deep
    assert p.counts()["inflow_buffer"] == 2 * 5 and (p.inflow > 0).sum() == 10


@pytest.mark.parametrize("dim", [2, 3])
def test_a_critical_entry_opens_the_rows_its_critical_depth_fills(dim):
    scene = _scene(dim, velocity=None, discharge=0.01, depth=0.2)
    scene.inflows[0].entry = "critical"
    (b,) = build_inflow_buffers(scene, L0, wall_layers=2, dummy_layers=0, gravity=9.8)
    width = 1.0 if dim == 2 else 0.2  # m: the face's lowest row, 10 points across in 3D
    assert b.row_count == 10
    for h_c_l0, rows in ((0.3, 1), (1.0, 1), (1.01, 2), (2.5, 3), (9.5, 10), (40.0, 10)):
        rate = width * np.sqrt(9.8 * (h_c_l0 * L0) ** 3)  # the rate whose critical depth is h_c_l0 l0
        assert b.entry_rows(rate) == rows
        assert b.entry_area(rate) == pytest.approx(rows * L0 * width)
    assert b.entry_rows(0.0) == 1  # a dry start enters through the lowest row
    np.testing.assert_allclose(b.row_thresholds(), width * np.sqrt(9.8 * (np.arange(1, 10) * L0) ** 3))
    x, _, _ = b.particles(0.0, first=1, count=1, below_row=3)
    assert len(x) == 3 * b.per_layer // 10 and x[:, -1].max() < 3 * L0  # only the three lowest rows


@pytest.mark.parametrize("dim", [2, 3])
def test_water_standing_downstream_deeper_than_h_c_opens_the_rows_it_fills(dim):
    scene = _scene(dim, velocity=None, discharge=0.001, depth=0.2)
    scene.inflows[0].entry = "critical"
    (b,) = build_inflow_buffers(scene, L0, wall_layers=2, dummy_layers=0, gravity=9.8)
    width = 1.0 if dim == 2 else 0.2
    rate = width * np.sqrt(9.8 * (0.5 * L0) ** 3)  # h_c = l0 / 2: one row when dry
    assert b.entry_rows(rate) == 1

    def pool(rows, x_from=0.5 * L0, x_to=4.0 * L0):  # lattice water, ``rows`` deep, at x_from .. x_to
        axes = [np.arange(x_from, x_to, L0)]
        if dim == 3:
            axes.append(np.arange(0.5 * L0, width, L0))
        axes.append(np.arange(0.5 * L0, rows * L0, L0))
        return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)

    for rows in (0, 1, 3, 6, 14):
        ahead = pool(rows)
        elsewhere = np.concatenate([pool(rows, -3.5 * L0, -0.5 * L0), pool(rows, 4.5 * L0, 8.0 * L0)])
        fluid = np.concatenate([ahead, elsewhere])  # the water behind the face or beyond 4 l0 does not count
        assert b.standing_depth(fluid) == pytest.approx(min(rows, 10) * L0)  # counted up to the face's top
        shifted = pool(rows, 0.8 * L0, 4.0 * L0)  # the same water 0.3 l0 further on: the same depth
        assert b.standing_depth(np.concatenate([shifted, elsewhere])) == pytest.approx(min(rows, 10) * L0)
        assert b.standing_rows(fluid) == min(rows, 10)
        assert b.entry_rows(rate, b.standing_rows(fluid)) == min(max(rows, 1), 10)
        assert b.area_into(rate, rows * L0) == pytest.approx(min(max(rows, 1), 10) * L0 * width)
    assert b.entry_rows(width * np.sqrt(9.8 * (4.5 * L0) ** 3), 3) == 5  # h_c deeper: h_c's rows
    face = scene.model_copy(deep=True)
    face.inflows[0].entry = "face"
    (fb,) = build_inflow_buffers(face, L0, wall_layers=2, dummy_layers=0)
    assert fb.entry_rows(rate, 3) == 10  # the whole face, whatever stands downstream


def test_a_critical_pistons_travel_is_the_integral_of_the_rate_over_the_open_area():
    scene = _scene(2, velocity=None, discharge=[[0.0, 0.0], [2.0, 0.08], [5.0, 0.0]], depth=0.2)
    scene.inflows[0].entry = "critical"
    (f,), (b,) = scene.inflows, build_inflow_buffers(scene, L0, wall_layers=2, dummy_layers=0, gravity=9.8)
    t = np.linspace(0.0, 6.0, 600_001)
    rate = np.interp(t, [0.0, 2.0, 5.0], [0.0, 0.08, 0.0])
    rows = np.clip(np.ceil((rate**2 / 9.8) ** (1 / 3) / L0 - 1e-7), 1, 10)  # h_c / l0, rounded up
    speed = rate / (rows * L0)  # m/s, a step each time a row opens or closes
    for end in (0.4, 2.0, 3.3, 6.0):
        m = t <= end  # the trapezoid rule errs by up to a sample's dt at each of the 18 steps
        assert travelled_by(f, b, end) == pytest.approx(trapezoid(speed[m], t[m]), abs=1e-5)
    # a gauging station's record: 2,000 points, each a row threshold or more apart at times
    t_station = np.linspace(0.5, 6.0, 2000)
    q_station = 0.04 + 0.035 * np.sin(7.0 * t_station) * np.cos(1.3 * t_station)
    station = f.model_copy(update={"discharge": np.column_stack([t_station, q_station]).tolist()})
    rate = np.interp(t, t_station, q_station)
    rows = np.clip(np.ceil((rate**2 / 9.8) ** (1 / 3) / L0 - 1e-7), 1, 10)
    assert travelled_by(station, b, 6.0) == pytest.approx(trapezoid(rate / (rows * L0), t), rel=1e-4)
    face = scene.model_copy(deep=True)
    face.inflows[0].entry = "face"
    (fb,) = build_inflow_buffers(face, L0, wall_layers=2, dummy_layers=0)
    assert travelled_by(f, b, 6.0) > 1.5 * travelled_by(face.inflows[0], fb, 6.0)  # the same volume, less area

"""A flood hydrograph routed along a dry channel with Manning friction
(configs/flood2d.yaml: 0 -> 0.08 m^2/s at 2 s -> 0 at 8 s, entering at its critical
depth, n = 0.0125, l0 = 0.01 m, here its first 7 s with steps of at most 4 ms): the
particle model's wave reaches the gauges 2 m and 6 m downstream when the shallow-water
model of the same channel, friction and inflow has it arrive, and its peak depth and
the volume it passes at 2 m follow that model's.

Measured (7 s): arrivals 2.38 / 5.44 s against 2.28 / 5.34 s; the peak depth at 2 m
0.0560 against 0.0534 m (+5 %); the volume through 2 m by 7 s 0.225 against 0.227 m^2
(-1 %); the shipped 2 ms steps give the same within 0.02 s and 0.5 %.  The whole 16 s
run: docs/validation/inflows.md."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation
from mpsframe.report.inflow_faces import fed_faces
from mpsframe.report.shallow_water import grid_from_scene, section_samples, simulate

trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2.0 has it as trapz only

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "flood2d.yaml"
T_END = 7.0  # s


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    out = tmp_path_factory.mktemp("flood")
    res = resolve_file(CONFIG, [f"run.end_time={T_END}", "numerics.dt=0.004", "outputs=[{type: gauges_csv}]"])
    assert run_simulation(res, out, progress=False)["status"] == "completed"
    gauges = np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)
    q = np.genfromtxt(out / "discharge.csv", delimiter=",", names=True)
    faces = fed_faces(res.as_dict())[1]  # the model is fed through the rows the particles enter by
    grid = grid_from_scene(res.config.scene, res.config.physics.gravity, 0.01, [b.area_into for b in faces])
    t, h, q_swe = simulate(grid, 9.8, 0.0125, T_END, [[2.0], [6.0]], sample_s=0.02,
                           sections=[section_samples(grid, [2.0], [1.0], 0.0)])
    return gauges, q, (t, h, q_swe[:, 0])


def _arrival(t, h, threshold=0.01):
    return float(t[np.argmax(h > threshold)])


def test_the_wave_arrives_when_the_shallow_water_model_has_it(both):
    gauges, _, (t, h, _) = both
    for k, name in enumerate(("x2", "x6")):
        assert _arrival(gauges["t_s"], gauges[name]) == pytest.approx(_arrival(t, h[:, k]), abs=0.15), name


def test_its_peak_and_volume_at_2_m_follow_the_shallow_water_model(both):
    gauges, q, (t, h, q_swe) = both
    assert gauges["x2"].max() == pytest.approx(h[:, 0].max(), rel=0.10)
    ours, theirs = trapezoid(q["x2_q_m2ps"], q["t_s"]), trapezoid(q_swe, t)
    assert ours == pytest.approx(theirs, rel=0.05)
    assert theirs > 0.2  # m^2: most of the 0.32 m^2 the inflow brings by 8 s has passed

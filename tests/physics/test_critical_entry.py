"""An inflow that enters at its critical depth (``entry: critical``) feeds a dry channel
with the energy the shallow-water model gives it: configs/flood2d.yaml without bed
friction, its first 5 s with steps of at most 4 ms.  Through the whole 0.15 m face the
water that falls from the top of the face runs ahead (its front reaches 6 m 0.50 s
before the model's and its peak discharge at 2 m is 7 % high); entering through the rows
its critical depth fills, the front reaches 6 m with the model's and the peak at 2 m
follows it.

Measured (5 s, 4 ms steps): the arrival at 6 m 4.66 s against the model's 4.52 s; the
peak discharge at 2 m 0.0637 against 0.0621 m^2/s (+3 %) (before the entry also
followed the water standing downstream: 4.64 s and +4 %).  The whole study, with and
without friction: docs/validation/inflows.md.  About 75 s; in the default suite since
the thirty-second session (behind the ``validation`` marker before, when the suite ran
in one process)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation
from mpsframe.report.inflow_faces import fed_faces
from mpsframe.report.shallow_water import grid_from_scene, section_samples, simulate

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "flood2d.yaml"
T_END = 5.0  # s


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    out = tmp_path_factory.mktemp("critical")
    res = resolve_file(CONFIG, [f"run.end_time={T_END}", "numerics.dt=0.004", "outputs=[{type: gauges_csv}]",
                                "numerics.stages.friction={type: none}", "scene.inflows.0.entry=critical"])
    assert run_simulation(res, out, progress=False)["status"] == "completed"
    gauges = np.genfromtxt(out / "gauges.csv", delimiter=",", names=True)
    q = np.genfromtxt(out / "discharge.csv", delimiter=",", names=True)
    scene, faces = fed_faces(res.as_dict())
    grid = grid_from_scene(scene, res.config.physics.gravity, 0.01, [b.area_into for b in faces])
    t, h, q_swe = simulate(grid, 9.8, 0.0, T_END, [[2.0], [6.0]], sample_s=0.02,
                           sections=[section_samples(grid, [2.0], [1.0], 0.0)])
    return gauges, q, (t, h, q_swe[:, 0])


def _arrival(t, h, threshold=0.01):
    return float(t[np.argmax(h > threshold)])


def test_the_front_reaches_6_m_with_the_shallow_water_models(both):
    gauges, _, (t, h, _) = both
    assert _arrival(gauges["t_s"], gauges["x6"]) == pytest.approx(_arrival(t, h[:, 1]), abs=0.25)


def test_the_peak_discharge_at_2_m_follows_the_shallow_water_model(both):
    _, q, (_, _, q_swe) = both
    assert q["x2_q_m2ps"].max() == pytest.approx(q_swe.max(), rel=0.06)

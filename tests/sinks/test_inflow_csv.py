"""The inflow_csv sink (mpsframe/sinks/inflow_csv.py): a discharge, a volume and a depth
column per inflow with their units in the names, added on its own when the scene has
inflows; in a real run its discharge is the hydrograph's, its volume the particles that
entered and its depth the face's, or the rows a critical entry opens."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import inflow_scenes
from mpsframe.sinks.base import Frame, freeze
from mpsframe.sinks.inflow_csv import InflowCsv, InflowCsvParams

import _synth as S


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


@pytest.mark.parametrize("dim,rate,volume", [(2, "m2ps", "m2"), (3, "m3ps", "m3")])
def test_columns_carry_the_units_of_the_dimension(tmp_path, dim, rate, volume):
    rows_in = [np.array([[0.5, 0.01 * i, 0.1], [0.25, 0.0, 0.06]]) for i in range(3)]
    frames = [Frame(t=i * S.DT, step=i, fields=freeze({"inflows": r})) for i, r in enumerate(rows_in)]
    sink = InflowCsv(InflowCsvParams())
    assert sink.fields_wanted() == frozenset({"inflows"})
    S.drive(sink, S.run_info(tmp_path, dim, 10), frames)
    rows = _rows(tmp_path / "inflows.csv")
    assert rows[0] == ["t_s", f"river_q_{rate}", f"river_volume_{volume}", "river_depth_m", f"tributary_q_{rate}",
                       f"tributary_volume_{volume}", "tributary_depth_m"]
    assert [float(c) for c in rows[3]] == pytest.approx([2 * S.DT, 0.5, 0.02, 0.1, 0.25, 0.0, 0.06])


def test_a_scene_with_inflows_records_its_hydrograph_and_the_volume_that_entered(tmp_path):
    from mpsframe.assembly import rundir
    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.assembly.run import run_simulation

    hydrograph = [[0.0, 0.0], [0.2, 0.05]]  # m^2/s
    scene = inflow_scenes.write(tmp_path / "c.yaml",
                                inflow_scenes.channel(2, 0.02, velocity=None, discharge=hydrograph, end_time=0.3))
    out = tmp_path / "run"
    summary = run_simulation(resolve_file(scene), rundir.create_run_dir(out), progress=False)
    assert summary["status"] == "completed" and "inflow_csv" in summary["sinks"]
    rows = _rows(out / "inflows.csv")
    assert rows[0] == ["t_s", "inlet_q_m2ps", "inlet_volume_m2", "inlet_depth_m"]
    t, q, volume, depth = np.array([[float(c) for c in r] for r in rows[1:]]).T
    np.testing.assert_allclose(depth, 0.1)  # the whole 0.1 m face: five rows of 0.02 m
    np.testing.assert_allclose(q, np.interp(t, *zip(*hydrograph)), rtol=1e-5, atol=1e-9)
    assert (np.diff(volume) >= 0).all() and volume[0] == 0.0
    one_layer = 5 * 0.02**2  # five lattice points on the 0.1 m face
    prescribed = np.where(t < 0.2, 0.125 * t**2, 0.005 + 0.05 * (t - 0.2))  # the hydrograph's integral, m^2
    # a layer enters when the piston has pushed half of it past the face: within half a layer
    assert (np.abs(volume - prescribed) <= 0.5 * one_layer + 1e-9).all()
    assert volume[-1] == pytest.approx(summary["injected_particles"] * 0.02**2, rel=1e-6)
    assert summary["injected_particles"] > 0
    assert json.loads((out / rundir.SUMMARY_FILE).read_text())["sinks"]["inflow_csv"]["written"] == len(t)

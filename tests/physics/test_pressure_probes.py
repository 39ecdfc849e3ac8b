"""Pressure probes in a real run: the 1 m tank (configs/tank2d.yaml) run through the
command line with probes on its side wall, on its bed and in the air.  After settling,
each probe reads the hydrostatic pressure of its point, rho g (H - l0/2 - z): the run's
free surface (P = 0, eq. 13's Dirichlet condition) stands at the top particles' centres,
l0/2 below the filled height.  Measured at 0.2-0.5 s: within 0.4 % at every wetted probe
(asserted 2 %), 0 Pa in the air.  ``mpsframe report`` then scores them."""
from __future__ import annotations

import csv

import numpy as np
import pytest

from mpsframe import cli

RHO_G = 1000.0 * 9.8
H, L0 = 1.0, 0.025
PROBES = {"wall_02": (0.0, 0.2), "wall_05": (0.0, 0.5), "wall_09": (0.0, 0.9), "bed": (0.25, 0.0),
          "air": (0.25, 1.2)}


@pytest.fixture(scope="module")
def tank_run(tmp_path_factory, mps):
    out = tmp_path_factory.mktemp("probes") / "run"
    probes = ", ".join(f"{{name: {n}, position: [{x}, {z}]}}" for n, (x, z) in PROBES.items())
    code = cli.main(["run", str(mps.REPO / "configs" / "tank2d.yaml"), "--out", str(out), "--no-progress",
                     "--set", "run.end_time=0.5", "--set", f"scene.probes=[{probes}]"])
    assert code == 0
    return out


def _series(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_probes_read_the_hydrostatic_pressure_of_their_points(tank_run):
    s = _series(tank_run / "pressures.csv")
    settled = s["t_s"] >= 0.2
    assert settled.sum() >= 6
    for name, (_, z) in PROBES.items():
        p = s[f"{name}_p_Pa"][settled]
        if name == "air":
            assert np.all(p == 0.0)
            continue
        expected = RHO_G * (H - L0 / 2 - z)
        assert np.all(np.abs(p - expected) < 0.02 * expected), (name, p.min(), p.max(), expected)


def test_the_report_scores_the_probes(tank_run, capsys):
    from mpsframe.report.build import make_report

    result = make_report(tank_run, log=lambda m: None)
    by_probe = {m.probe: m for m in result.pressure}
    assert set(by_probe) == set(PROBES)
    assert by_probe["bed"].peak == pytest.approx(RHO_G * (H - L0 / 2), rel=0.02)
    assert np.isnan(by_probe["bed"].nrms)  # no measured pressure to score against
    assert (tank_run / "report" / "pressures.png").is_file()
    assert "## Pressure at the probes" in (tank_run / "report" / "metrics.md").read_text()

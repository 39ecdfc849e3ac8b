"""The report's pressure metrics (mpsframe/report/pressure_section.py): a record that
matches the measured one scores nRMS 0 and no rise error; a late one shows its delay as
the rise error; without a reference the rise is taken at a tenth of the simulated peak."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mpsframe.report.pressure_section import pressure_metrics

T = np.linspace(0.0, 2.0, 801)


def _impact(t, t0):
    """A pressure record (Pa) that rises at t0 to 4 kPa and settles at 3 kPa."""
    s = np.clip((t - t0) / 0.05, 0.0, None)
    return np.where(t < t0, 0.0, 3000.0 + 1000.0 * np.exp(-s) * np.minimum(s, 1.0) * math.e)


def test_a_record_matching_the_measured_one_scores_zero():
    measured = (T[::4], _impact(T[::4], 0.6))
    m = pressure_metrics("P1", "pressures.csv", T, _impact(T, 0.6), measured)
    assert m.nrms == pytest.approx(0.0, abs=1e-12)
    assert m.rise_error == pytest.approx(0.0, abs=1e-9)
    assert m.peak == pytest.approx(m.measured_peak, rel=1e-6)


def test_a_late_record_shows_its_delay_and_an_error():
    measured = (T[::4], _impact(T[::4], 0.6))
    m = pressure_metrics("P1", "pressures.csv", T, _impact(T, 0.75), measured)
    assert m.rise_error == pytest.approx(0.15, abs=0.0051)  # the sampling step of the record
    assert m.nrms > 0.1
    assert m.mean < m.measured_mean


def test_without_a_reference_the_rise_is_at_a_tenth_of_the_peak():
    m = pressure_metrics("P1", "pressures.csv", T, _impact(T, 0.6))
    assert m.rise == pytest.approx(0.6, abs=0.0051)
    assert math.isnan(m.nrms) and math.isnan(m.measured_peak)


def test_the_running_mean_averages_over_its_centred_window():
    from mpsframe.report.pressure_section import running_mean

    t = np.arange(0.0, 1.0, 0.01)
    p = np.where(np.arange(len(t)) % 2 == 0, 0.0, 2000.0)  # a spiky record alternating 0 / 2 kPa
    m = running_mean(t, p, 0.1)
    assert np.allclose(m[10:-10], 1000.0, rtol=0.1)  # 10 or 11 samples: 1000 +- 100 Pa
    p[50] = np.nan
    assert np.isfinite(running_mean(t, p, 0.1)[50])  # a missing sample leaves the window's others


def test_the_report_scores_the_running_mean_beside_the_raw_record(tmp_path, capsys):
    from mpsframe import cli

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    out = tmp_path / "run"
    assert cli.main(["run", str(root / "configs" / "tank2d.yaml"), "--out", str(out), "--no-progress",
                     "--set", "run.end_time=0.1", "--set", "scene.probes=[{name: bed, position: [0.25, 0.0]}]"]) == 0
    from mpsframe.report.build import make_report

    result = make_report(out, log=lambda m: None, overrides=["report.pressure_mean_s=0.02"])
    assert [m.probe for m in result.pressure] == ["bed", "bed, 0.02 s mean"]
    assert result.pressure[1].peak <= result.pressure[0].peak

"""Gauge metrics on synthetic series with known answers."""
import csv

import numpy as np
import pytest

from mpsframe.report.metrics import (GaugeMetrics, arrival_time, clock_offset, compare_gauge, metrics_markdown,
                                     nrms_error, write_metrics_csv)

T = np.arange(0.0, 20.0, 0.01)


def wave(t, t0=3.0, h0=0.0, amp=0.4):
    """Dry (or h0-wet) gauge hit by a front at t0, peak amp above h0 at t0 + 2 s."""
    s = np.clip(t - t0, 0.0, None)
    return h0 + amp * (s / 2.0) * np.exp(1.0 - s / 2.0)


def test_shifted_copy_gives_the_shift_as_arrival_error():
    m = compare_gauge("P", T, wave(T, t0=3.5), T, wave(T, t0=3.0))
    assert m.arrival_meas_s == pytest.approx(3.0, abs=0.03)
    assert m.arrival_error_s == pytest.approx(0.5, abs=1e-9)
    assert m.arrival_ok is False  # beyond the default 0.3 s tolerance


def test_an_error_at_the_tolerance_on_the_sample_grid_meets_it():
    """2.10 - 1.80 is 0.30000000000000004 in floating point: printed +0.30, within 0.3 s;
    one sample more is not."""
    grid = np.round(np.arange(0.0, 6.0, 0.05), 2)
    step = lambda t, t0: np.where(t >= t0 - 1e-12, 0.1, 0.0)  # noqa: E731
    at = compare_gauge("G3", grid, step(grid, 2.10), grid, step(grid, 1.80), arrival_tolerance_s=0.3)
    assert at.arrival_error_s > 0.3 and f"{at.arrival_error_s:+.2f}" == "+0.30"
    assert at.arrival_ok is True
    beyond = compare_gauge("G3", grid, step(grid, 2.15), grid, step(grid, 1.80), arrival_tolerance_s=0.3)
    assert beyond.arrival_ok is False


def test_scaled_copy_gives_peak_error_and_identical_gives_zero():
    m = compare_gauge("P", T, 1.2 * wave(T), T, wave(T))
    assert m.peak_error_m == pytest.approx(0.08, abs=1e-6)
    assert m.peak_error_rel == pytest.approx(0.2, abs=1e-6)
    same = compare_gauge("P", T, wave(T), T, wave(T))
    assert same.nrms == 0.0 and same.arrival_error_s == 0.0 and same.peak_error_m == 0.0
    assert same.n_points == len(T)


def test_nrms_is_rms_over_measured_peak_on_the_overlap():
    t_meas = np.array([0.0, 1.0, 2.0, 3.0, 50.0])  # last point outside the simulated record
    h_meas = np.array([0.0, 0.5, 1.0, 0.5, 9.0])
    t_sim = np.array([0.0, 3.0])
    h_sim = np.array([0.1, 0.1 + 3 * 1.0])  # linear, evaluated at the measured times
    err = np.interp(t_meas[:4], t_sim, h_sim) - h_meas[:4]
    nrms, n = nrms_error(t_sim, h_sim, t_meas, h_meas)
    assert n == 4 and nrms == pytest.approx(np.sqrt(np.mean(err**2)) / 1.0)


def test_wet_gauges_use_their_own_initial_depth():
    # Pool gauge (CADAM G20-like, 0.15 m) and a draining reservoir gauge (building G6-like).
    m = compare_gauge("P4", T, wave(T, 7.5, h0=0.15), T, wave(T, 7.4, h0=0.15))
    assert m.h0_meas_m == 0.15 and m.arrival_error_s == pytest.approx(0.1, abs=1e-9)
    drain = 0.40 - 0.02 * np.clip(T - 1.0, 0.0, None)
    a = arrival_time(T, drain, 0.01)
    assert a == pytest.approx(1.5, abs=0.011)  # |h - 0.40| > 0.01 m after 0.5 s of 0.02 m/s drawdown


def test_late_starting_record_takes_the_simulated_initial_depth():
    # A digitized record that begins at the front (no t = 0 point) is compared from h(0) = sim's.
    t_meas = np.array([1.34, 1.34, 1.40, 2.0])
    h_meas = np.array([0.02, 0.03, 0.05, 0.2])
    m = compare_gauge("P1", T, wave(T, 1.3), t_meas, h_meas)
    assert m.h0_meas_m == 0.0 and m.arrival_meas_s == 1.34


def test_threshold_float_slack_and_none_without_arrival():
    t = np.array([0.0, 1.0, 2.0])
    assert arrival_time(t, np.array([0.15, 0.16, 0.21]), 0.01) == 2.0  # 0.16 - 0.15 is not > 0.01
    assert arrival_time(t, np.zeros(3), 0.01) is None
    assert arrival_time(np.array([]), np.array([]), 0.01) is None
    m = compare_gauge("P", T, np.zeros_like(T), T, wave(T))
    assert m.arrival_sim_s is None and m.arrival_error_s is None and m.arrival_ok is None


def test_persistence_ignores_a_one_sample_spike():
    h = np.zeros_like(T)
    h[100] = 0.3  # splash at 1.0 s
    h[T >= 4.0] = 0.2
    assert arrival_time(T, h, 0.01) == pytest.approx(1.0)
    assert arrival_time(T, h, 0.01, persist_s=0.05) == pytest.approx(4.0)


def test_partial_simulation_limits_peak_and_rms_to_the_overlap():
    short = T < 4.0
    m = compare_gauge("P", T[short], wave(T[short]), T, wave(T))
    assert m.overlap_end_s == pytest.approx(T[short][-1])
    assert m.peak_meas_m == pytest.approx(wave(np.array([T[short][-1]]))[0])
    assert m.nrms == pytest.approx(0.0)


def test_no_reference_gives_sim_only_row_and_tables_render(tmp_path):
    m = compare_gauge("free", T, wave(T))
    assert m.reference is None and m.arrival_sim_s == pytest.approx(3.0, abs=0.03) and m.peak_sim_m == pytest.approx(0.4, abs=1e-3)
    rows = [m, compare_gauge("P", T, wave(T, 3.2), T, wave(T), reference="cadam_triangular_sill:G4")]
    md = metrics_markdown(rows)
    assert md.count("\n") == 4 and "| free | — |" in md and "+0.20" in md
    write_metrics_csv(rows, tmp_path / "m.csv")
    with open(tmp_path / "m.csv") as fh:
        back = list(csv.DictReader(fh))
    assert [r["gauge"] for r in back] == ["free", "P"]
    assert back[0]["arrival_meas_s"] == "" and float(back[1]["arrival_error_s"]) == pytest.approx(0.2)
    assert set(back[0]) == set(GaugeMetrics.__dataclass_fields__)


def test_simulated_arrival_counts_the_direction_of_the_measured_one():
    # a pool that settles by 0.02 m before the bore arrives: the fall is not the arrival
    settle = wave(T, 7.5, h0=0.15) - 0.02 * np.clip((T - 3.0) / 1.0, 0.0, 1.0)
    m = compare_gauge("P4", T, settle, T, wave(T, 7.4, h0=0.15))
    assert m.arrival_sim_s == pytest.approx(7.5, abs=0.35) and m.arrival_sim_s > 7.0
    assert arrival_time(T, settle, 0.01, 0.15) < 4.0  # either direction: the settling
    # a reservoir gauge: the measured depth falls, so the simulated fall is its arrival
    drain_m = 0.40 - 0.02 * np.clip(T - 1.0, 0.0, None)
    drain_s = 0.40 - 0.02 * np.clip(T - 1.2, 0.0, None)
    m = compare_gauge("G6", T, drain_s, T, drain_m)
    assert m.arrival_error_s == pytest.approx(0.2, abs=0.011)


def test_clock_offset_finds_the_shift_of_a_delayed_copy():
    # a drawdown 0.40 m -> 0.30 m; the simulated one is the measured one 0.13 s later
    def drawdown(t):
        return 0.4 - 0.1 * np.clip(t - 0.8, 0.0, None) / (1.0 + np.clip(t - 0.8, 0.0, None))
    t_meas = np.arange(0.0, 6.0, 0.01)
    late = clock_offset(T, drawdown(T - 0.13), t_meas, drawdown(t_meas), 0.0, 6.0)
    assert late.shift_s == pytest.approx(0.13, abs=1e-9) and late.rms_m < 1e-4 < late.rms_unshifted_m
    # the whole scan is kept: 101 shifts of 0.01 s, its least misfit the one quoted
    assert len(late.shifts_s) == len(late.rms_by_shift_m) == 101 and late.rms_m == late.rms_by_shift_m.min()
    assert late.rms_at(0.0) == late.rms_unshifted_m
    early = clock_offset(T, drawdown(T + 0.2), t_meas, drawdown(t_meas), 0.0, 6.0)
    assert early.shift_s == pytest.approx(-0.2, abs=1e-9)
    # every shift is scored on the same samples: those inside the record for all of them
    assert late.n_points == early.n_points == int(((t_meas >= 0.5) & (t_meas <= 6.0)).sum())
    with pytest.raises(ValueError, match="inside the simulated record"):
        clock_offset(T, drawdown(T), t_meas, drawdown(t_meas), 25.0, 30.0)

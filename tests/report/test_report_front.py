"""``report.front``: the surge front of a 2D column from a run's snapshots, scored in
Martin & Moyce's variables (Z = x/a, T = n t sqrt(g/a), n^2 = H/a) against a packaged
measured front, and the residual height at the back wall (H = h / height against
tau = t sqrt(g/a)) against a measured one (mpsframe/report/front.py)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from mpsframe import references
from mpsframe.report.build import make_report
from mpsframe.report.rundir import ReportError
from mpsframe.report.front import Column, compare_front, compare_wall_height, front_at_depth, front_position, \
    wall_height

A, H, G, L0 = 0.1, 0.2, 9.8, 0.005  # m, m, m/s^2, m: the n^2 = 2 column of configs/collapse2d.yaml
MM = "martin_moyce_1952:front_a2.25in_table"
MM_HEIGHT = "martin_moyce_1952:height_a2.25in_table"


def synthetic_front(T: float) -> float:
    """The front the synthetic run is built with, Z(T)."""
    return 1.0 + 0.5 * T


def synthetic_height(tau: float) -> float:
    """The back-wall height the synthetic run is built with, H(tau)."""
    return 1.0 - 0.25 * tau


def snapshot(Z: float, H_wall: float = 0.5) -> dict:
    """A bed layer of fluid reaching Z (its last particle centre l0/2 short of Z a), a
    column at the back wall H_wall H high, a splash drop ahead of the layer above the
    H/8 band (not the front), a drop beside the wall 2 l0 out (not the wall's water),
    and a wall row."""
    x_end = Z * A - 0.5 * L0
    fluid = np.column_stack([np.linspace(0.5 * L0, x_end, 40), np.full(40, 0.5 * L0)])
    column = np.column_stack([np.full(30, 0.5 * L0), np.linspace(1.5 * L0, H_wall * H - 0.5 * L0, 30)])
    drops = [[x_end + 0.2, 0.3 * H], [2.5 * L0, 1.5 * H]]
    wall = np.column_stack([np.arange(0.0, 1.0, L0), np.full(200, -0.5 * L0)])
    x = np.vstack([fluid, column, drops, wall])
    types = np.r_[np.zeros(72, np.int8), np.ones(200, np.int8)]
    return {"x": x, "v": np.zeros_like(x), "p": np.zeros(len(x)), "type": types,
            "surface": np.zeros(len(x), bool)}


def make_collapse_run(root, writers, snapshot_writer, T_reached: float, status: str = "completed",
                      report: dict | None = None):
    write_common, _ = writers
    scale = math.sqrt(2.0 * G / A)  # T = t sqrt(2 g / a) for n^2 = 2
    config = {"scene": {"name": "collapse_test", "dimension": 2,
                        "fluid": [{"min": [0.0, 0.0], "max": [A, H]}]},
              "physics": {"gravity": [0.0, -G]}, "run": {"end_time": 3.5 / scale}, "numerics": {"l0": L0},
              "report": report if report is not None else {"front": {"reference": MM, "T_max": 3.0}}}
    run = root / f"collapse_{status}"
    write_common(run, config, status, T_reached / scale, 3.5 / scale)
    Ts = np.arange(0.0, T_reached + 1e-9, 0.05)
    snapshot_writer(run, [(T / scale, k, snapshot(synthetic_front(T), synthetic_height(T / 2 ** 0.5)))
                          for k, T in enumerate(Ts)])
    return run


def test_front_position_ignores_a_drop_above_the_base_band():
    column = Column(x0=0.0, z0=0.0, a=A, height=H)
    snap = snapshot(1.7)
    assert front_position(snap["x"], snap["type"], column, L0) == pytest.approx(1.7)
    # without fluid near the base there is no front
    high = snap["x"].copy()
    high[:, 1] += H
    assert math.isnan(front_position(high, snap["type"], column, L0))


def test_wall_height_is_the_top_of_the_water_within_l0_of_the_wall():
    column = Column(x0=0.0, z0=0.0, a=A, height=H)
    snap = snapshot(1.7, H_wall=0.6)
    assert wall_height(snap["x"], snap["type"], column, L0) == pytest.approx(0.6)  # not the drop 2 l0 out
    away = snap["x"].copy()
    away[:, 0] += 2 * L0  # nothing within l0 of the wall
    assert math.isnan(wall_height(away, snap["type"], column, L0))


def test_front_at_depth_drops_the_thin_tip():
    column = Column(x0=0.0, z0=0.0, a=A, height=H)
    # a stepped wedge, 40 strips of l0 out from the wall: strip i holds 10 - i // 4
    # particles, so it stands (10 - i // 4) l0 deep, from 10 l0 at the wall to one
    # particle (l0 deep) in the last four strips; the tip is at 40 l0 = 2 a
    pts = [((i + 0.5) * L0, (k + 0.5) * L0) for i in range(40) for k in range(10 - i // 4)]
    x = np.array(pts)
    types = np.zeros(len(x), np.int8)
    assert front_position(x, types, column, L0) == pytest.approx(2.0)  # the tip
    # shallower than 1.5 l0 from strip 36 on; shallower than 4.5 l0 from strip 24 on
    assert front_at_depth(x, types, column, L0, 1.5 * L0) == pytest.approx(36 * L0 / A)
    assert front_at_depth(x, types, column, L0, 4.5 * L0) == pytest.approx(24 * L0 / A)
    # any particle makes a strip wet: the body's front is then the tip
    assert front_at_depth(x, types, column, L0, 0.5 * L0) == pytest.approx(front_position(x, types, column, L0))
    # a drop thrown high above a shallow strip does not make it deep: 10 strips 10
    # particles deep, then 10 strips 2 deep, a drop half the column's height above strip 10
    pts = [((i + 0.5) * L0, (k + 0.5) * L0) for i in range(20) for k in range(10 if i < 10 else 2)]
    drop = np.array(pts + [(10.5 * L0, 0.5 * H)])
    assert front_at_depth(drop, np.zeros(len(drop), np.int8), column, L0, 5 * L0) == pytest.approx(10 * L0 / A)


def test_compare_wall_height_uses_tau():
    column = Column(x0=0.0, z0=0.0, a=A, height=H)
    t = np.linspace(0.0, 0.3, 31)
    tau = t * math.sqrt(G / A)
    c = compare_wall_height(MM_HEIGHT, column, G, t, 1.0 - 0.2 * tau, np.array([0.5, 1.0, 9.0]),
                            np.array([0.9, 0.7, 0.1]))
    assert np.allclose(c.T, tau) and list(c.T_meas) == [0.5, 1.0]  # tau = 9 is beyond the record
    assert np.allclose(c.error, [0.9 / 0.9 - 1, 0.8 / 0.7 - 1])
    assert c.value_symbol == "H" and c.time_symbol == "τ"


def test_compare_front_scales_time_by_the_column():
    # a wide column, n^2 = 1/2: T = sqrt(H/a) sqrt(g/a) t; scored only inside the record
    column = Column(x0=0.0, z0=0.0, a=0.6, height=0.3)
    scale = math.sqrt(0.5) * math.sqrt(G / 0.6)
    t = np.linspace(0.0, 1.0 / scale, 11)  # T from 0 to 1
    c = compare_front("x:y", column, G, t, 1.0 + t * scale, np.array([0.0, 0.5, 0.9, 1.5]),
                      np.array([1.0, 1.25, 2.0, 2.0]))
    assert np.allclose(c.T, t * scale)
    assert list(c.T_meas) == [0.5, 0.9]  # T = 0 is the release, T = 1.5 beyond the record
    assert np.allclose(c.error, [1.5 / 1.25 - 1, 1.9 / 2.0 - 1])
    assert c.largest == pytest.approx(0.2) and c.T_at_largest == 0.5 and c.ok is False


def test_report_scores_the_front_at_every_measured_point(tmp_path, run_dir_writer, snapshot_writer):
    run = make_collapse_run(tmp_path, run_dir_writer, snapshot_writer, T_reached=3.5)
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    T_m, Z_m = references.load_reference(MM)
    scored = T_m <= 3.0
    c = result.front
    assert np.allclose(c.T_meas, T_m[scored]) and len(c.T_meas) == 13
    assert np.allclose(c.error, synthetic_front(T_m[scored]) / Z_m[scored] - 1.0, atol=1e-9)
    assert c.ok == (c.largest <= 0.10)
    for name in ("front.png", "front.csv", "front_errors.csv"):
        assert (tmp_path / "rep" / name).is_file()
    rows = np.loadtxt(tmp_path / "rep" / "front_errors.csv", delimiter=",", skiprows=1)
    assert rows.shape == (13, 4) and np.allclose(rows[:, 3], c.error)
    md = (tmp_path / "rep" / "metrics.md").read_text()
    assert "## Surge front" in md and f"{100 * c.largest:.1f} %" in md and "Martin and W.J. Moyce" in md
    assert result.wall_height is None and "## Residual height" not in md  # not asked for


def test_report_scores_the_back_wall_height(tmp_path, run_dir_writer, snapshot_writer):
    run = make_collapse_run(tmp_path, run_dir_writer, snapshot_writer, T_reached=3.5,
                            report={"front": {"reference": MM, "T_max": 3.0, "height_reference": MM_HEIGHT}})
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    tau_m, H_m = references.load_reference(MM_HEIGHT)
    scored = tau_m <= 3.5 / 2 ** 0.5  # inside the record (T = 3.5)
    c = result.wall_height
    assert np.allclose(c.T_meas, tau_m[scored]) and len(c.T_meas) == 11
    assert np.allclose(c.error, synthetic_height(tau_m[scored]) / H_m[scored] - 1.0, atol=1e-9)
    for name in ("wall_height.png", "wall_height.csv", "wall_height_errors.csv"):
        assert (tmp_path / "rep" / name).is_file()
    md = (tmp_path / "rep" / "metrics.md").read_text()
    assert "## Residual height at the back wall" in md and f"largest |H error| {100 * c.largest:.1f} %" in md


def test_a_stopped_run_is_scored_as_far_as_it_went(tmp_path, run_dir_writer, snapshot_writer):
    run = make_collapse_run(tmp_path, run_dir_writer, snapshot_writer, T_reached=1.5, status="stopped")
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    assert result.partial and list(result.front.T_meas) == [0.41, 0.84, 1.19, 1.43]


def test_front_not_asked_for_or_not_scorable(tmp_path, run_dir_writer, snapshot_writer, run3d):
    run = make_collapse_run(tmp_path, run_dir_writer, snapshot_writer, T_reached=1.0, report={})
    plain = make_report(run, tmp_path / "rep", log=lambda m: None)
    assert plain.front is None and not (tmp_path / "rep" / "front.png").exists()
    # asked for by --set where it cannot be scored (a 3D run, an unknown front): refused, as
    # check refuses it in a scene file; these printed a note and exited 0
    asked = [(run3d, f"report.front={{reference: {MM}}}", "report.front (from --set"),
             (run, f"report.front.reference={MM}_nope", "report.front.reference (from --set"),
             (run, "report.front.height_reference=nope", "report.front.height_reference (from --set")]
    for run_dir, change, named in asked:
        with pytest.raises(ReportError, match=re.escape(named)):
            make_report(run_dir, tmp_path / "rep3", log=lambda m: None,
                        overrides=[change] if run_dir is run3d else [f"report.front={{reference: {MM}}}", change])
    # in the run's own config (a data set renamed since the run): a note, the rest is written
    stale = make_collapse_run(tmp_path / "stale", run_dir_writer, snapshot_writer, T_reached=1.0,
                              report={"front": {"reference": "martin_moyce_1952:front_renamed"}})
    logged = []
    kept = make_report(stale, tmp_path / "rep4", log=logged.append, overrides=["report.arrival_tolerance_s=0.2"])
    assert kept.front is None and any("no front was scored" in m for m in logged)
    assert (tmp_path / "rep4" / "metrics.md").is_file()


def layered_snapshot(Z: float, Z_body: float) -> dict:
    """A bed layer one particle deep out to Z, with a second layer on it out to Z_body
    (Z a and Z_body a whole strips of l0), and a wall row."""
    n, n_body = round(Z * A / L0), round(Z_body * A / L0)
    fluid = [((i + 0.5) * L0, 0.5 * L0) for i in range(n)] + [((i + 0.5) * L0, 1.5 * L0) for i in range(n_body)]
    wall = np.column_stack([np.arange(0.0, 1.0, L0), np.full(200, -0.5 * L0)])
    x = np.vstack([np.array(fluid), wall])
    types = np.r_[np.zeros(len(fluid), np.int8), np.ones(len(wall), np.int8)]
    return {"x": x, "v": np.zeros_like(x), "p": np.zeros(len(x)), "type": types,
            "surface": np.zeros(len(x), bool)}


def test_report_scores_the_front_of_the_surge_body(tmp_path, run_dir_writer, snapshot_writer):
    # the tip runs at Z = 1 + 0.5 T, the two-particle-deep body 0.2 a behind it; the
    # snapshots every 0.1 in T put both on whole strips, so the interpolated curves are exact
    write_common, _ = run_dir_writer
    scale = math.sqrt(2.0 * G / A)
    config = {"scene": {"name": "collapse_body_test", "dimension": 2,
                        "fluid": [{"min": [0.0, 0.0], "max": [A, H]}]},
              "physics": {"gravity": [0.0, -G]}, "run": {"end_time": 3.5 / scale}, "numerics": {"l0": L0},
              "report": {"front": {"reference": MM, "T_max": 3.0, "body_depths_a": [0.01, 0.075]}}}
    run = tmp_path / "collapse_body"
    write_common(run, config, "completed", 3.5 / scale, 3.5 / scale)
    Ts = np.round(np.arange(0.0, 3.5 + 1e-9, 0.1), 10)
    snapshot_writer(run, [(T / scale, k, layered_snapshot(synthetic_front(T), synthetic_front(T) - 0.2))
                          for k, T in enumerate(Ts)])
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    T_m, Z_m = references.load_reference(MM)
    scored = T_m <= 3.0
    assert np.allclose(result.front.error, synthetic_front(T_m[scored]) / Z_m[scored] - 1.0, atol=1e-9)
    # 0.01 a = 0.2 l0: any particle makes a strip that deep, so the body's front is the tip;
    # 0.075 a = 1.5 l0: only the two-layer body is that deep
    tip, body = result.body_fronts[0.01], result.body_fronts[0.075]
    assert np.allclose(tip.error, result.front.error, atol=1e-9)
    assert np.allclose(body.error, (synthetic_front(T_m[scored]) - 0.2) / Z_m[scored] - 1.0, atol=1e-9)
    rows = np.loadtxt(tmp_path / "rep" / "body_front_errors.csv", delimiter=",", skiprows=1)
    assert rows.shape == (26, 5) and np.allclose(rows[rows[:, 0] == 0.075, 4], body.error)
    md = (tmp_path / "rep" / "metrics.md").read_text()
    assert "## Front of the surge's body" in md
    assert f"| 0.075 | {100 * body.largest:.1f} % | {body.T_at_largest:.2f} | 13 |" in md
    # not asked for: no section, no file
    plain = make_collapse_run(tmp_path, run_dir_writer, snapshot_writer, T_reached=3.5)
    assert make_report(plain, tmp_path / "plain", log=lambda m: None).body_fronts == {}
    assert not (tmp_path / "plain" / "body_front_errors.csv").exists()

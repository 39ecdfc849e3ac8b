"""`make_report` on synthetic 2D/3D run directories: files, metrics, partial records."""
import csv

import numpy as np
import pytest
import yaml

from mpsframe.config.report import ReportConfig
from mpsframe.report.build import make_report

PNG = b"\x89PNG\r\n\x1a\n"


def _rows(path):
    with open(path) as fh:
        return {r["gauge"]: r for r in csv.DictReader(fh)}


def _assert_pngs(out, names):
    for n in names:
        assert (out / n).read_bytes()[:8] == PNG, n


def test_2d_completed_run(run2d, gauge_shift_s):
    logs = []
    res = make_report(run2d, log=logs.append)
    out = run2d / "report"
    _assert_pngs(out, ["gauges.png", "free_surface.png"])
    assert not res.partial and not any("PARTIAL" in m for m in logs)
    rows = _rows(out / "metrics.csv")
    assert float(rows["P1"]["arrival_error_s"]) == pytest.approx(gauge_shift_s, abs=0.011)
    assert float(rows["P1"]["arrival_meas_s"]) == pytest.approx(1.34)
    assert float(rows["P4"]["arrival_meas_s"]) == pytest.approx(7.43)  # above the 0.15 m pool
    assert rows["Pfree"]["reference"] == "" and rows["Pfree"]["nrms"] == ""
    md = (out / "metrics.md").read_text()
    assert "partial" not in md.lower() and "Hiver" in md and "| P1 |" in md
    # The requested 3.3 s has no snapshot: the nearest (4.0 s) is used and said so.
    assert any("requested t = 3.3 s -> snapshot t = 4.0000 s" in m for m in logs)


def test_2d_stopped_run_is_marked_partial(run2d_stopped, tmp_path, gauge_shift_s):
    logs = []
    res = make_report(run2d_stopped, out_dir=tmp_path / "elsewhere", log=logs.append)
    out = tmp_path / "elsewhere"
    assert res.partial and not (run2d_stopped / "report").exists()
    _assert_pngs(out, ["gauges.png", "free_surface.png"])
    assert "partial" in logs[0].lower()
    assert "PARTIAL record" in (out / "metrics.md").read_text()
    rows = _rows(out / "metrics.csv")
    assert float(rows["P1"]["overlap_end_s"]) == pytest.approx(10.0)
    assert float(rows["P1"]["arrival_error_s"]) == pytest.approx(gauge_shift_s, abs=0.011)


def test_3d_completed_run(run3d):
    logs = []
    res = make_report(run3d, log=logs.append)
    out = run3d / "report"
    _assert_pngs(out, ["gauges.png", "centreline_profile.png", "speed_map.png"])
    assert not res.partial
    with open(out / "centreline_profile.csv") as fh:
        prof = list(csv.DictReader(fh))
    depth = np.array([float(r["depth_m"]) for r in prof])
    assert len({r["t_snapshot_s"] for r in prof}) == 2
    assert np.allclose(depth, 0.1, atol=0.005)  # the synthetic slab is 0.1 m deep
    rows = _rows(out / "metrics.csv")
    assert rows["G6"]["nrms"] and float(rows["G6"]["nrms"]) == pytest.approx(0.0)  # copy of the data
    md = (out / "metrics.md").read_text()
    assert "Soares-Frazao" in md and "dropped" in md
    assert any("speed map: requested t = 1 s -> snapshot t = 1.0000 s" in m for m in logs)


def test_3d_killed_run_without_summary_is_partial(run3d_killed):
    logs = []
    res = make_report(run3d_killed, log=logs.append)
    assert res.partial and "summary.json" in logs[0]
    assert "PARTIAL" in (run3d_killed / "report" / "metrics.md").read_text()
    assert any("beyond the end of the record" in m for m in logs)  # 2.3 s requested, ran to 1.5 s
    _assert_pngs(run3d_killed / "report", ["gauges.png", "centreline_profile.png", "speed_map.png"])


def test_times_beyond_a_partial_record_draw_its_last_state_once(run3d_killed):
    logs = []
    make_report(run3d_killed, log=logs.append, overrides=["report.profile_times=[0.0, 2.3, 2.8]"])
    with open(run3d_killed / "report" / "centreline_profile.csv") as fh:
        drawn = sorted({float(r["t_snapshot_s"]) for r in csv.DictReader(fh)})
    assert drawn == [0.0, 1.0]  # 2.3 s draws the last snapshot; 2.8 s would draw it again
    assert any("requested t = 2.8 s is not drawn: the record ends at t = 1.5 s" in m for m in logs), logs


def test_empty_profile_times_draw_no_profile(run3d_killed, run2d, tmp_path):
    """report.profile_times: [] drew the 4 spread snapshots, as if it were left out."""
    logs = []
    make_report(run3d_killed, out_dir=tmp_path / "three", log=logs.append, overrides=["report.profile_times=[]"])
    assert not (tmp_path / "three" / "centreline_profile.png").exists()
    assert "note: report.profile_times is empty; no centre-line water-level profile." in logs
    assert (tmp_path / "three" / "speed_map.png").is_file()  # the rest is drawn
    logs = []
    make_report(run2d, out_dir=tmp_path / "two", log=logs.append, overrides=["report.profile_times=[]"])
    assert not (tmp_path / "two" / "free_surface.png").exists()
    assert "note: report.profile_times is empty; no free-surface figure." in logs
    assert (tmp_path / "two" / "gauges.png").is_file()


def test_defaults_without_report_section_or_snapshots(run3d):
    cfg = yaml.safe_load((run3d / "config.resolved.yaml").read_text())
    del cfg["report"], cfg["numerics"]
    (run3d / "config.resolved.yaml").write_text(yaml.safe_dump(cfg))
    logs = []
    make_report(run3d, log=logs.append)
    assert any("l0 missing" in m for m in logs) and any("centreline not set" in m for m in logs)
    assert (run3d / "report" / "speed_map.png").is_file()


def test_report_config_defaults_and_strictness():
    c = ReportConfig()
    assert c.gauge_threshold_m == 0.01 and c.profile_times is None and c.level_estimator == "volume"
    with pytest.raises(ValueError):
        ReportConfig(unknown=1)
    with pytest.raises(ValueError):
        ReportConfig(speed_map={"region": [[1.0, 0.0], [0.0, 1.0]]})
    with pytest.raises(ValueError):
        ReportConfig(centreline=[[0.0, 0.0]])


def test_removed_particles_are_reported(run2d):
    import json
    summary = run2d / "summary.json"
    data = json.loads(summary.read_text())
    logs = []
    make_report(run2d, log=logs.append)
    assert not any("open domain boundary" in m for m in logs)
    summary.write_text(json.dumps({**data, "removed_particles": 3}))
    logs = []
    make_report(run2d, log=logs.append)
    assert any("3 fluid particle(s) left through an open domain boundary" in m for m in logs)


def test_shallow_water_reference_beside_the_gauges(tmp_path, run_dir_writer):
    """report.shallow_water draws the scene's depth-averaged model and judges it like the
    run: fed with the model's own depths as 'the run', both arrivals agree."""
    from pathlib import Path

    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.report.shallow_water import grid_from_scene, simulate

    _write_common, _write_gauges = run_dir_writer
    cfg = resolve_file(Path(__file__).resolve().parents[2] / "configs" / "cadam2d.yaml",
                       ["run.end_time=6.0"]).config
    config = cfg.model_dump(mode="json")
    config["report"]["shallow_water"] = {"cell_m": 0.1}
    run = tmp_path / "cadam_swe"
    _write_common(run, config, "completed", 6.0, 6.0)
    names = [g.name for g in cfg.scene.gauges]
    grid = grid_from_scene(cfg.scene, cfg.physics.gravity, 0.1)
    t, h = simulate(grid, 9.8, 0.0125, 6.0, [g.position for g in cfg.scene.gauges])
    _write_gauges(run, t, {name: h[:, k] for k, name in enumerate(names)})
    logs = []
    res = make_report(run, log=logs.append)
    assert any("shallow-water reference: Manning n = 0.0125" in m for m in logs)
    md = (run / "report" / "metrics.md").read_text()
    assert "## Shallow-water reference" in md and "n = 0.0125, 0.1 m cells" in md
    swe_section = md.split("## Shallow-water reference")[1]
    p1 = next(line for line in swe_section.splitlines() if line.startswith("| P1 |"))
    run_p1 = next(m for m in res.metrics if m.gauge == "P1")
    assert run_p1.arrival_sim_s == pytest.approx(1.09, abs=0.03)  # the model itself, as 'the run'
    assert f"| {run_p1.arrival_sim_s:.2f} | 1.34 |" in p1
    # without the key, no reference; with a scene the model cannot take, a note instead
    config["report"]["shallow_water"] = None
    config["physics"]["gravity"] = [9.8, 0.0]
    run2 = tmp_path / "cadam_no_swe"
    _write_common(run2, config, "completed", 6.0, 6.0)
    _write_gauges(run2, t, {name: h[:, k] for k, name in enumerate(names)})
    make_report(run2, log=logs.append)
    assert "Shallow-water" not in (run2 / "report" / "metrics.md").read_text()
    logs.clear()
    make_report(run2, log=logs.append, overrides=["report.shallow_water={cell_m: 0.1}"])
    assert any("no shallow-water reference" in m and "gravity" in m for m in logs)


def test_clock_check_finds_the_shift_built_into_the_run(run2d, gauge_shift_s, tmp_path):
    # P4 (CADAM G20, the pool) is the measured record delayed by gauge_shift_s
    logs: list[str] = []
    res = make_report(run2d, out_dir=tmp_path / "rep", log=logs.append, overrides=["report.clock_gauge=P4"])
    assert res.clock.shift_s == pytest.approx(gauge_shift_s, abs=0.011)
    assert res.clock.rms_m < res.clock.rms_unshifted_m
    md = (tmp_path / "rep" / "metrics.md").read_text()
    assert "## Clock check" in md and f"s = {res.clock.shift_s:+.2f} s" in md
    # the scan behind it: the misfit at eleven shifts across +-0.5 s and at the best one
    assert "| shift s (s) | -0.50 | -0.40 |" in md and f"| {res.clock.shift_s:+.2f} |" in md
    assert f"| RMS (mm) | {1e3 * res.clock.rms_at(-0.5):.1f} |" in md
    p1 = next(m for m in res.metrics if m.gauge == "P1")
    assert f"| P1 | {p1.arrival_error_s:+.2f} | {p1.arrival_error_s - res.clock.shift_s:+.2f} |" in md
    assert any("clock check at P4" in m for m in logs)
    # over the record's first part only: fewer samples, said in the section, the same shift
    early = make_report(run2d, out_dir=tmp_path / "early", log=lambda m: None,
                        overrides=["report.clock_gauge=P4", "report.clock_until_s=15"])
    assert 0 < early.clock.n_points < res.clock.n_points
    assert early.clock.shift_s == pytest.approx(gauge_shift_s, abs=0.011)
    assert "up to t = 15 s (report.clock_until_s)" in (tmp_path / "early" / "metrics.md").read_text()
    # not asked for: no section
    plain = make_report(run2d, out_dir=tmp_path / "plain", log=lambda m: None)
    assert plain.clock is None and "## Clock check" not in (tmp_path / "plain" / "metrics.md").read_text()


def test_arrivals_rescored_at_further_thresholds(run2d, gauge_shift_s, tmp_path):
    # P1 is CADAM G4 delayed by gauge_shift_s.  Where the digitized record rises steeply
    # (to 0.06 m within 0.04 s) the error at 0.05 m is that delay; at 0.2 m the record's
    # points are 0.56 s apart, and its first point above 0.2 m comes after the simulated
    # (interpolated) crossing, so only the order of the arrivals is asserted there
    res = make_report(run2d, out_dir=tmp_path / "rep", log=lambda m: None,
                      overrides=["report.arrival_thresholds_m=[0.05, 0.2]"])
    assert sorted(res.arrival_at_threshold) == [0.05, 0.2]
    p1 = {t: next(m for m in rows if m.gauge == "P1") for t, rows in res.arrival_at_threshold.items()}
    assert p1[0.05].arrival_error_s == pytest.approx(gauge_shift_s, abs=0.011)
    assert p1[0.2].arrival_meas_s > p1[0.05].arrival_meas_s > res.metrics[0].arrival_meas_s
    assert p1[0.2].arrival_sim_s > p1[0.05].arrival_sim_s > res.metrics[0].arrival_sim_s
    # an unreferenced gauge gets a simulated arrival and no error
    free = next(m for m in res.arrival_at_threshold[0.05] if m.gauge == "Pfree")
    assert free.arrival_sim_s is not None and free.arrival_error_s is None
    with open(tmp_path / "rep" / "arrival_thresholds.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["threshold_m"]) for r in rows if r["gauge"] == "P1"] == [0.01, 0.05, 0.2]
    assert float(next(r for r in rows if r["gauge"] == "P1" and r["threshold_m"] == "0.2")["arrival_sim_s"]) \
        == pytest.approx(p1[0.2].arrival_sim_s)
    md = (tmp_path / "rep" / "metrics.md").read_text()
    assert "## Arrival at other thresholds" in md and "| gauge | 0.01 m (the metric) | 0.05 m | 0.2 m |" in md
    assert f"{p1[0.2].arrival_sim_s:.2f} / {p1[0.2].arrival_meas_s:.2f} ({p1[0.2].arrival_error_s:+.2f})" in md
    # not asked for: no section, no file
    plain = make_report(run2d, out_dir=tmp_path / "plain", log=lambda m: None)
    assert plain.arrival_at_threshold == {} and not (tmp_path / "plain" / "arrival_thresholds.csv").exists()
    assert "## Arrival at other thresholds" not in (tmp_path / "plain" / "metrics.md").read_text()


def test_a_running_record_says_whether_its_process_is_alive(run2d_stopped):
    """summary.json says 'running' both while a run goes and after it was killed; the
    report tells the two apart by the pid it records (mpsframe/processes.py)."""
    import json
    import subprocess
    import sys

    from mpsframe.report.rundir import open_run_dir

    summary = {**json.loads((run2d_stopped / "summary.json").read_text()), "status": "running"}
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()  # its pid no longer runs
    going = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", "mpsframe"])
    try:
        for pid, says in ((gone.pid, "it was killed"), (going.pid, f"Process {going.pid} is still running it")):
            (run2d_stopped / "summary.json").write_text(json.dumps({**summary, "pid": pid}))
            status = open_run_dir(run2d_stopped).status
            assert status.partial and status.status == "running" and says in status.note, status.note
    finally:
        going.kill()
        going.wait()


def test_a_running_record_reaches_as_far_as_its_series(run2d_stopped):
    """A run still going (or killed) last wrote summary.json at its start or a checkpoint,
    while its gauges and snapshots went on: the report said "simulated to t = 1.318 s"
    and "the record ends at t = 2.366 s, and its last snapshot (t = 3.0000 s)", and
    shaded the series beyond as not simulated."""
    import json

    from mpsframe.report.rundir import open_run_dir

    stopped = open_run_dir(run2d_stopped).status
    t_series = stopped.t_reached
    summary = json.loads((run2d_stopped / "summary.json").read_text())
    (run2d_stopped / "summary.json").write_text(json.dumps({**summary, "status": "running", "t_reached": 4.0,
                                                            "pid": None}))
    status = open_run_dir(run2d_stopped).status
    assert status.partial and status.t_reached == t_series > 4.0
    assert f"simulated to t = {t_series:.3f} s of end_time" in status.note
    # a stopped run's summary was written at its end: it is taken as it is
    (run2d_stopped / "summary.json").write_text(json.dumps({**summary, "t_reached": 4.0}))
    assert open_run_dir(run2d_stopped).status.t_reached == 4.0


def test_the_gauges_and_snapshots_are_read_where_the_outputs_put_them(run2d, gauge_shift_s):
    """A run whose outputs name another gauge file and snapshot folder: the report read
    gauges.csv and snapshots/ only, said there were none and drew no gauge or snapshot."""
    cfg = yaml.safe_load((run2d / "config.resolved.yaml").read_text())
    cfg["outputs"] = [{"type": "gauges_csv", "every_s": 0.05, "file": "coarse.csv"},
                      {"type": "gauges_csv", "every_s": 0.01, "file": "depths.csv"},
                      {"type": "snapshots_npz", "every_s": 2.0, "directory": "frames"}]
    (run2d / "config.resolved.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    (run2d / "gauges.csv").rename(run2d / "depths.csv")
    lines = (run2d / "depths.csv").read_text().splitlines()
    (run2d / "coarse.csv").write_text("\n".join(lines[:1] + lines[1::5]) + "\n")
    (run2d / "snapshots").rename(run2d / "frames")
    logs = []
    make_report(run2d, log=logs.append)
    out = run2d / "report"
    _assert_pngs(out, ["gauges.png", "free_surface.png"])
    rows = _rows(out / "metrics.csv")
    assert float(rows["P1"]["arrival_error_s"]) == pytest.approx(gauge_shift_s, abs=0.011)
    assert any("the report reads depths.csv, which has the most samples" in m for m in logs)


def test_a_missing_or_damaged_snapshot_is_left_out_with_a_note(run2d, tmp_path):
    """One snapshot cut short (a copy broken off, a disk error) stopped the whole report
    with exit 2; a missing one was left out unsaid.  Both are left out, and said."""
    from mpsframe.report.rundir import open_run_dir

    entries = open_run_dir(run2d).snapshots
    assert len(entries) >= 3
    entries[1].path.write_bytes(entries[1].path.read_bytes()[:100])
    entries[2].path.unlink()
    logs = []
    result = make_report(run2d, out_dir=tmp_path / "rep", log=logs.append)
    assert (tmp_path / "rep" / "metrics.md").is_file() and result is not None
    run = open_run_dir(run2d)
    assert [e.path for e in run.snapshots] == [e.path for k, e in enumerate(entries) if k not in (1, 2)]
    notes = " ".join(run.notes)
    assert f"are missing, and left out: {entries[2].path.name}" in notes
    assert f"are not whole .npz files (cut short or damaged), and left out: {entries[1].path.name}" in notes
    assert any("left out" in m for m in logs)

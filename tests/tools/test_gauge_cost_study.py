"""tools/gauge_cost_study.py: each l0 is run and scored by the report's own metrics, an
existing run directory is scored without re-running, and the JSON has one row each."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml

from mpsframe.report.build import make_report


def test_runs_each_l0_and_scores_it_as_the_report_does(tmp_path, mps):
    scene = mps.tiny_scene_dict(
        scene={"gauges": [{"name": "g20", "position": [0.25], "reference": "cadam_triangular_sill:G20"}]},
        run={"end_time": 0.4, "gauge_interval": 0.02},
    )
    config = mps.write_scene(tmp_path / "tiny.yaml", scene)
    out = tmp_path / "study.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "gauge_cost_study.py"), str(config),
                           "--l0", "0.05", "0.1", "--t-end", "0.4", "--runs-dir", str(tmp_path / "runs"),
                           "--out", str(out)], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["rows"]
    assert [r["l0"] for r in rows] == [0.05, 0.1]
    assert rows[0]["fluid"] == 100 and rows[1]["fluid"] == 25  # 10 x 10 and 5 x 5 on the 0.5 m block
    assert all(r["status"] == "completed" and r["steps"] == 200 and r["wall_time_s"] > 0 for r in rows)
    summary = json.loads((Path(rows[0]["run_dir"]) / "summary.json").read_text())
    assert rows[0]["particles"] == sum(summary["particles"].values()) == rows[0]["particles_at_end"]  # no outlet in the tiny tank
    assert rows[0]["solver_iterations_mean"] == summary["solver"]["iterations_mean"] > 0
    assert rows[0]["relative_residual_max"] == summary["solver"]["relative_residual_max"] <= 1e-8
    assert "| 0.05 | 0 | " in proc.stdout and "g20 nRMS" in proc.stdout
    # the code it ran on, so that a result can be told stale later
    head = subprocess.run(["git", "-C", str(mps.REPO), "rev-parse", "HEAD"], capture_output=True, text=True)
    code = json.loads(out.read_text())["code"]
    assert code["commit"] == (head.stdout.strip() if head.returncode == 0 else None)
    if head.returncode == 0:  # which tracked files differed from the commit, if any
        dirty = subprocess.run(["git", "-C", str(mps.REPO), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout
        assert code["modified"] == bool(dirty.strip())
        assert code["modified_paths"] == sorted(line[3:].strip() for line in dirty.splitlines() if line.strip())
    # the scores are the report's, over the same window
    report = make_report(rows[0]["run_dir"], tmp_path / "rep", log=lambda m: None,
                         overrides=["report.metrics_until_s=0.4"])
    (m,) = report.metrics
    assert rows[0]["gauges"]["g20"]["nrms"] == m.nrms and m.nrms is not None
    # an existing run directory is scored, not re-run
    again = tmp_path / "again.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "gauge_cost_study.py"), str(config),
                           "--t-end", "0.4", "--run", rows[1]["run_dir"], "--out", str(again)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (row,) = json.loads(again.read_text())["rows"]
    assert row["variant"] is None and row["steps"] == rows[1]["steps"] and row["l0"] == 0.1
    assert row["differs_from_config"] == {}  # the config at the run's l0, run to the study's end
    # ... and a run of another variant says which: here scored against a config of other viscosity
    other = mps.write_scene(tmp_path / "other.yaml", {**scene, "physics": {**scene.get("physics", {}), "nu": 1e-3}})
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "gauge_cost_study.py"), str(other),
                           "--t-end", "0.4", "--run", rows[1]["run_dir"], "--out", str(again)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (row,) = json.loads(again.read_text())["rows"]
    nu = yaml.safe_load((Path(rows[1]["run_dir"]) / "config.resolved.yaml").read_text())["physics"]["nu"]
    assert nu != 1e-3 and row["differs_from_config"] == {"physics.nu": nu}


def test_an_interrupt_stops_the_study_after_the_run_in_progress(tmp_path, mps):
    """Ctrl-C lets the run in progress finish its step and close its outputs: it is
    scored as a stopped row, and the spacings after it are not run."""
    import signal
    import time

    scene = mps.tiny_scene_dict(
        scene={"gauges": [{"name": "g20", "position": [0.25], "reference": "cadam_triangular_sill:G20"}]},
        run={"end_time": 200.0, "gauge_interval": 0.02},
    )
    config = mps.write_scene(tmp_path / "tiny.yaml", scene)
    out, runs = tmp_path / "study.json", tmp_path / "runs"
    proc = subprocess.Popen([sys.executable, str(mps.REPO / "tools" / "gauge_cost_study.py"), str(config),
                             "--l0", "0.05", "0.1", "--t-end", "200", "--runs-dir", str(runs), "--out", str(out),
                             "--variant", "physics.nu=2e-6"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    gauges = runs / "l0_0.05_v0" / "gauges.csv"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and (not gauges.is_file() or len(gauges.read_text().splitlines()) < 20):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    (row,) = json.loads(out.read_text())["rows"]
    assert row["status"] == "stopped" and 0 < row["t_reached"] < 200 and row["variant_overrides"] == []
    assert sorted(p.name for p in runs.iterdir()) == ["l0_0.05_v0"]
    assert "SIGINT received" in stderr and "Traceback" not in stderr


def test_a_probe_with_a_measured_pressure_is_scored_beside_the_gauges(tmp_path, mps):
    # the tiny tank's bed pressure against Buchner's record, which starts at 0.50 s: a
    # meaningless pairing, but the numbers are the report's, over the records' overlap
    scene = mps.tiny_scene_dict(
        scene={"probes": [{"name": "bed", "position": [0.25, 0.0], "reference": "buchner_2002:P1"}]},
        run={"end_time": 0.6, "gauge_interval": 0.01},
    )
    config = mps.write_scene(tmp_path / "tiny.yaml", scene)
    out = tmp_path / "study.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "gauge_cost_study.py"), str(config),
                           "--l0", "0.1", "--t-end", "0.6", "--runs-dir", str(tmp_path / "runs"),
                           "--out", str(out)], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (row,) = json.loads(out.read_text())["rows"]
    report = make_report(row["run_dir"], tmp_path / "rep", log=lambda m: None,
                         overrides=["report.metrics_until_s=0.6"])
    (m,) = report.pressure
    assert row["probes"]["bed"]["nrms"] == m.nrms > 0
    assert row["probes"]["bed"]["mean_p_Pa"] == m.mean > 0
    assert "bed rise err (s)" in proc.stdout and "bed nRMS" in proc.stdout


def test_a_bad_variant_is_refused_before_the_first_run(tmp_path, mps):
    # tools/study_output.bad_variant: the last variant of a long study is checked before
    # the config as given runs, and the error is one paragraph naming it
    config = mps.write_scene(tmp_path / "tiny.yaml", mps.tiny_scene_dict())
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "gauge_cost_study.py"), str(config),
                           "--l0", "0.05", "--t-end", "0.1", "--runs-dir", str(tmp_path / "runs"),
                           "--variant", "numerics.stages.ppe_source={type: mixed, gamma: 0.0}",
                           "--variant", "numerics.stages.ppe_source={type: ecz}", "--out", str(tmp_path / "s.json")],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.startswith("gauge_cost_study: error: invalid config: numerics.stages.ppe_source.type")
    assert "did you mean 'ecs'?" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "runs").exists() and not (tmp_path / "s.json").exists()


def test_a_study_with_nothing_to_run_or_to_score_is_refused(tmp_path, mps):
    """Without --l0 or --run, or on a scene with no measured gauge or probe, it wrote a
    JSON of no rows (or rows of no score) and exited 0."""
    tool = str(mps.REPO / "tools" / "gauge_cost_study.py")
    measured = mps.write_scene(tmp_path / "measured.yaml", mps.tiny_scene_dict(
        scene={"gauges": [{"name": "g20", "position": [0.25], "reference": "cadam_triangular_sill:G20"}]}))
    plain = mps.write_scene(tmp_path / "plain.yaml", mps.tiny_scene_dict())
    for args, needle in (([measured, "--t-end", "0.4"], "give --l0 (spacings to run) or --run"),
                         ([measured, "--t-end", "-1", "--l0", "0.1"], "--t-end must be a positive time"),
                         ([plain, "--t-end", "0.4", "--l0", "0.1"], "has no gauge or probe with a measured reference")):
        proc = subprocess.run([sys.executable, tool, *map(str, args), "--out", str(tmp_path / "s.json")],
                              capture_output=True, text=True, timeout=120, cwd=tmp_path)
        assert proc.returncode == 2 and needle in proc.stderr, proc.stderr
        assert not (tmp_path / "s.json").exists()

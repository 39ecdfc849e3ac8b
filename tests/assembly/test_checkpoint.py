"""A run saves its resumable state while it goes (run.checkpoint_every_wall_s): a run
killed with SIGKILL is continued by `mpsframe resume` from its last checkpoint and ends
in the state of the run that was never killed, with the same gauge record; a run that is
still going is not resumed beside itself."""
from __future__ import annotations

import csv
import json
import signal
import time

import numpy as np
import pytest

from mpsframe.assembly import rundir
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation

COLLAPSE = {
    "scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.4]}]},
    "numerics": {"courant": 0.2},
    "run": {"end_time": 0.6, "gauge_interval": 0.004, "checkpoint_every_wall_s": 0.05},
}


def _saved_step(path) -> int:
    try:
        with np.load(path) as z:
            return int(z["step"])
    except (OSError, ValueError, KeyError):
        return -1


def _rows(path):
    with open(path, newline="") as fh:
        return [[float(c) for c in r] for r in list(csv.reader(fh))[1:]]


def _kill_after(mps, scene, out, steps):
    """Start `mpsframe run`, SIGKILL it once its checkpoint holds ``steps`` steps."""
    proc = mps.popen_cli("run", scene, "--out", out, "--no-progress")
    try:
        deadline = time.monotonic() + 120
        while _saved_step(out / rundir.FINAL_STATE_FILE) < steps:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no checkpoint came"
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(60)
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL


def test_a_killed_run_resumes_from_its_checkpoint(mps, tmp_path):
    scene = mps.write_scene(tmp_path / "collapse.yaml", mps.tiny_scene_dict(**COLLAPSE))
    whole = tmp_path / "whole"
    whole.mkdir()
    ended = run_simulation(resolve_file(scene), whole, progress=False)
    killed = tmp_path / "killed"
    _kill_after(mps, scene, killed, 40)
    assert json.loads((killed / rundir.SUMMARY_FILE).read_text())["status"] == "running"
    saved = _saved_step(killed / rundir.FINAL_STATE_FILE)
    assert 40 <= saved < ended["steps"]

    r = mps.run_cli("resume", killed, "--no-progress")
    assert r.returncode == 0, r.stderr
    assert f"(step {saved}) (the run was killed: from its last checkpoint)" in r.stderr
    summary = json.loads((killed / rundir.SUMMARY_FILE).read_text())
    assert summary["status"] == "completed" and summary["steps"] == ended["steps"]
    assert [s["status"] for s in summary["segments"]] == ["killed", "completed"]
    assert summary["segments"][0]["steps"] == saved
    with np.load(whole / rundir.FINAL_STATE_FILE) as a, np.load(killed / rundir.FINAL_STATE_FILE) as b:
        assert np.abs(a["x"] - a["x"][0]).max() > 0.1  # the column collapsed
        for key in ("x", "v", "p", "type"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-12, err_msg=key)
    # one record: every row of the run that was never killed, none twice, none between
    a, b = _rows(whole / "gauges.csv"), _rows(killed / "gauges.csv")
    assert len(b) == len(a)
    np.testing.assert_allclose(np.array(b), np.array(a), rtol=0, atol=1e-12)


def test_a_run_still_going_is_not_resumed(mps, tmp_path):
    # water at rest for a minute: it is still going when resume is tried
    scene = mps.write_scene(tmp_path / "tank.yaml", mps.tiny_scene_dict(run={"end_time": 60.0, "checkpoint_every_wall_s": 0.05}))
    out = tmp_path / "going"
    proc = mps.popen_cli("run", scene, "--out", out, "--no-progress")
    try:
        deadline = time.monotonic() + 120
        while _saved_step(out / rundir.FINAL_STATE_FILE) < 1:
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.02)
        r = mps.run_cli("resume", out, "--no-progress")
        assert r.returncode == 2
        assert f"it is still running (process {proc.pid})" in mps.assert_one_paragraph_error(r.stderr)
        assert proc.poll() is None  # the refusal left the run alone
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(120)
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == 143
    assert json.loads((out / rundir.SUMMARY_FILE).read_text())["status"] == "stopped"


def test_checkpoints_can_be_switched_off(mps, tmp_path):
    cfg = mps.tiny_scene_dict(run={"checkpoint_every_wall_s": None})
    res = resolve_file(mps.write_scene(tmp_path / "off.yaml", cfg))
    assert res.config.run.checkpoint_every_wall_s is None
    with pytest.raises(Exception, match="checkpoint_every_wall_s"):
        resolve_file(mps.write_scene(tmp_path / "zero.yaml", mps.tiny_scene_dict(run={"checkpoint_every_wall_s": 0})))


def test_a_run_killed_before_its_first_checkpoint_says_so(mps, tmp_path):
    out = tmp_path / "early"
    out.mkdir()
    rundir.write_summary(out, {"status": "running", "steps": 3})
    (out / rundir.CONFIG_FILE).write_text("scene: {}\n")
    r = mps.run_cli("resume", out)
    assert r.returncode == 2
    assert "before its first checkpoint" in mps.assert_one_paragraph_error(r.stderr)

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


def _saved(path, key="step") -> float:
    """The saved state's step (or ``key``: t), -1 while there is none."""
    try:
        with np.load(path) as z:
            return z[key].item()
    except (OSError, ValueError, KeyError):
        return -1


def _saved_step(path) -> int:
    return int(_saved(path))


def _rows(path):
    with open(path, newline="") as fh:
        return [[float(c) for c in r] for r in list(csv.reader(fh))[1:]]


def _kill_after(mps, scene, out, steps, until=lambda: True):
    """Start `mpsframe run`, SIGKILL it once its checkpoint holds ``steps`` steps and ``until()``."""
    proc = mps.popen_cli("run", scene, "--out", out, "--no-progress")
    try:
        deadline = time.monotonic() + 120
        while _saved_step(out / rundir.FINAL_STATE_FILE) < steps or not until():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no checkpoint came"
            time.sleep(0.01)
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


def test_the_recordings_of_a_killed_run_hold_every_frame_once(mps, tmp_path):
    """A checkpoint puts the recordings' frames up to it on disk, and the killed segment's
    .mcap and .rrd go on past it; the resumed run cuts them back to it, so the segments
    together hold the frames of the run never killed, each once."""
    pytest.importorskip("mcap_ros2")
    pytest.importorskip("rerun")
    from rerun.chunk import RrdReader

    from mpsframe.sinks.mcap_sink import iter_messages

    def clock(path):
        return [m.log_time for _, ch, m in iter_messages(path) if ch.topic == "/clock"] if path.is_file() else []

    def clouds(path):  # ns of the point clouds, in the order the file holds them
        return [t for c in RrdReader(str(path)).stream().to_chunks() if str(c.entity_path) == "/particles"
                for t in c.to_record_batch().column("sim_time").cast("int64").to_pylist()]

    # the MCAP chunks go to disk every 0.01 s, so frames past a checkpoint reach it before
    # the kill; rerun's batches go at their own pace, so its frames up to the checkpoint
    # are on disk at the kill only because the checkpoint put them there
    outputs = [{"type": "mcap", "every_s": 0.004, "flush_every_wall_s": 0.01}, {"type": "rerun", "every_s": 0.02}]
    cfg = mps.tiny_scene_dict(**COLLAPSE, outputs=outputs)
    cfg["run"]["checkpoint_every_wall_s"] = 0.1
    scene = mps.write_scene(tmp_path / "collapse.yaml", cfg)
    whole = tmp_path / "whole"
    whole.mkdir()
    run_simulation(resolve_file(scene), whole, progress=False)
    for attempt in range(3):  # a checkpoint may land between the look and the kill: try again
        killed = tmp_path / f"killed{attempt}"
        _kill_after(mps, scene, killed, 1, until=lambda: max(clock(killed / "run.mcap"), default=-1)
                    > _saved(killed / rundir.FINAL_STATE_FILE, "t") * 1e9)
        saved = _saved(killed / rundir.FINAL_STATE_FILE, "t")
        if max(clock(killed / "run.mcap")) > saved * 1e9:
            break
    else:
        pytest.fail("no kill came between a checkpoint and the next with frames past it on disk")
    r = mps.run_cli("resume", killed, "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "run.mcap cut back to t = " in r.stdout and "run.rrd cut back to t = " in r.stdout  # the end's table
    said = " ".join(r.stderr.split())  # and before the first step
    assert "mpsframe: mcap: run.mcap cut back to t = " in said and "mpsframe: rerun: run.rrd cut back to t = " in said
    first, second = clock(killed / "run.mcap"), clock(killed / "run.seg1.mcap")
    assert max(first) <= saved * 1e9 + 1 < min(second)
    assert first + second == clock(whole / "run.mcap")
    assert clouds(killed / "run.rrd") + clouds(killed / "run.seg1.rrd") == clouds(whole / "run.rrd")

"""The run directory helpers (mpsframe/assembly/rundir.py): default name, refusal of a
directory that would mix two runs, safe --overwrite, atomic strict-JSON summary, npz keys."""
from __future__ import annotations

import json
import math
import re
import time

import numpy as np
import pytest

from mpsframe.assembly import rundir


def test_default_name_and_suffix(tmp_path):
    now = time.mktime((2024, 5, 6, 7, 8, 9, 0, 0, -1))
    p = rundir.default_run_dir("tank", tmp_path / "runs", now)
    assert p == tmp_path / "runs" / "tank-20240506-070809"
    p.mkdir(parents=True)
    assert rundir.default_run_dir("tank", tmp_path / "runs", now).name == "tank-20240506-070809-2"
    assert re.fullmatch(r"x-\d{8}-\d{6}", rundir.default_run_dir("x").name)


def test_refuses_non_empty_and_guards_overwrite(tmp_path):
    rundir.check_run_dir(tmp_path / "new")  # missing: fine
    (tmp_path / "empty").mkdir()
    rundir.check_run_dir(tmp_path / "empty")  # empty: fine
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("x")
    with pytest.raises(rundir.RunDirError, match="not empty"):
        rundir.check_run_dir(other)
    with pytest.raises(rundir.RunDirError, match="previous run directory"):
        rundir.create_run_dir(other, overwrite=True)
    assert (other / "notes.txt").exists()
    (tmp_path / "afile").write_text("x")
    with pytest.raises(rundir.RunDirError, match="not a directory"):
        rundir.check_run_dir(tmp_path / "afile")


def test_overwrite_replaces_a_previous_run(tmp_path):
    old = rundir.create_run_dir(tmp_path / "r")
    rundir.write_config(old, "scene: {}\n")
    (old / "gauges.csv").write_text("t_s\n")
    new = rundir.create_run_dir(tmp_path / "r", overwrite=True)
    assert new.is_dir() and list(new.iterdir()) == []


def test_overwrite_refuses_the_directory_of_a_run_still_going(tmp_path):
    """--overwrite deleted the files of a run that was still writing them (it then failed
    on its own missing files); the pid in summary.json tells a live run from a killed one."""
    import subprocess
    import sys

    old = rundir.create_run_dir(tmp_path / "r")
    rundir.write_config(old, "scene: {}\n")
    going = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", "mpsframe"])
    try:
        rundir.write_summary(old, {"status": "running", "pid": going.pid})
        with pytest.raises(rundir.RunDirError, match=f"a run still going \\(process {going.pid}\\)"):
            rundir.create_run_dir(old, overwrite=True)
        assert (old / rundir.CONFIG_FILE).is_file()
    finally:
        going.kill()
        going.wait()
    assert rundir.create_run_dir(old, overwrite=True) == old  # killed: replaced
    assert list(old.iterdir()) == []


def test_summary_is_atomic_strict_json(tmp_path):
    rundir.write_summary(tmp_path, {"a": math.nan, "b": np.float64(1.5), "c": [np.int64(2), math.inf], "d": {"e": None}})
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]  # no .tmp left behind
    text = (tmp_path / "summary.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": None, "b": 1.5, "c": [2, None], "d": {"e": None}}
    assert rundir.read_summary(tmp_path)["b"] == 1.5


def test_state_npz_keys(tmp_path):
    arrays = {"x": np.zeros((3, 2)), "v": np.ones((3, 2)), "p": np.zeros(3), "type": np.zeros(3, np.int8),
              "surface": np.zeros(3, bool), "n": np.zeros(3)}
    path = rundir.write_final_state(tmp_path, 0.25, 7, arrays)
    assert path.name == "final_state.npz"
    with np.load(path) as z:
        assert set(z.files) == {"t", "step", "x", "v", "p", "type", "surface"}
        assert float(z["t"]) == 0.25 and int(z["step"]) == 7
    assert sorted(p.name for p in tmp_path.iterdir()) == ["final_state.npz"]

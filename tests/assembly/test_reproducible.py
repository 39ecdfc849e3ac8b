"""The same config gives the same result: two runs of a small 3D dam break with the
building case's stages (pbicgstab, corrected gradient, collision, Manning friction)
end in bit-identical states.  The first test runs them as `mpsframe run` on two numba
threads whatever the test process has (pytest-xdist workers have one, tests/conftest.py):
a parallel reduction whose order depended on thread timing would break it."""
from __future__ import annotations

import json

import numpy as np

from mpsframe.assembly import rundir
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation

DAM_BREAK_3D = {
    "scene": {
        "name": "dam3d",
        "dimension": 3,
        "domain": {"min": [0.0, 0.0, 0.0], "max": [0.8, 0.3, 0.5]},
        "fluid": [{"min": [0.0, 0.0, 0.0], "max": [0.3, 0.3, 0.3]}],
        "solids": [{"type": "tank", "min": [0.0, 0.0, 0.0], "max": [0.8, 0.3, 0.5]}],
    },
    "numerics": {
        "l0": 0.03, "dt": 0.002, "courant": 0.2,
        "stages": {"solver": {"type": "pbicgstab"}, "gradient": {"type": "corrected"},
                   "collision": {"type": "pairwise"}, "friction": {"type": "manning", "n": 0.01}},
    },
    "run": {"end_time": 0.06, "progress": False},
}


def _final_state(tmp_path, mps, name):
    path = mps.write_scene(tmp_path / f"{name}.yaml", DAM_BREAK_3D)
    out = rundir.create_run_dir(tmp_path / name)
    summary = run_simulation(resolve_file(path, []), out, progress=False)
    assert summary["status"] == "completed" and summary["steps"] >= 30
    return np.load(out / rundir.FINAL_STATE_FILE)


def _final_state_on_two_threads(tmp_path, mps, name):
    path = mps.write_scene(tmp_path / f"{name}.yaml", DAM_BREAK_3D)
    out = tmp_path / name
    r = mps.run_cli("run", path, "--out", out, "--no-progress", env={"NUMBA_NUM_THREADS": "2"})
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["machine"]["numba_threads"] == 2 and summary["steps"] >= 30
    return np.load(out / rundir.FINAL_STATE_FILE)


def test_two_runs_of_a_3d_dam_break_end_bit_identical(tmp_path, mps):
    a = _final_state_on_two_threads(tmp_path, mps, "first")
    b = _final_state_on_two_threads(tmp_path, mps, "second")
    assert a["t"] == b["t"] and a["step"] == b["step"]
    moved = np.abs(a["v"]).max()
    assert moved > 0.1  # the column is collapsing: the test compares a flow, not a lake at rest
    for key in ("x", "v", "p", "surface"):
        assert np.array_equal(a[key], b[key]), key


def test_dropping_the_skin_at_r_star_changes_no_bit(tmp_path, mps, monkeypatch):
    """The phases from the collision to the correction read the pairs within their radii
    at r* instead of the step's list with its skin (pipeline.pairs_at_r_star); kept in
    the list's order, every sum is the same, so the run is the one with the skin."""
    from mpsframe.assembly import pipeline

    dropped = []
    pairs_within = pipeline.pairs_within

    def counting(*args):
        lists = pairs_within(*args)
        dropped.append(args[2].shape[0] - lists[1].shape[0])  # pairs of the skin left out
        return lists

    monkeypatch.setattr(pipeline, "pairs_within", counting)
    monkeypatch.setattr(pipeline, "PAIR_RATIO_WORTH_DROPPING", 0.0)  # every step drops its skin
    without_skin = _final_state(tmp_path, mps, "without_skin")
    assert len(dropped) >= 30 and max(dropped) > 0.2 * len(without_skin["x"])  # the skin held pairs
    monkeypatch.setattr(pipeline, "PAIR_RATIO_WORTH_DROPPING", float("inf"))  # every step keeps its skin
    with_skin = _final_state(tmp_path, mps, "with_skin")
    for key in ("x", "v", "p"):
        np.testing.assert_array_equal(without_skin[key], with_skin[key], err_msg=key)


def test_measuring_the_first_frame_changes_nothing_of_the_run(tmp_path, mps, monkeypatch):
    """Simulation.measure_start gives the first frame its n and free surface; the run
    after it is the run without it, to the bit."""
    from mpsframe.assembly.pipeline import Simulation

    measured = _final_state(tmp_path, mps, "measured")
    monkeypatch.setattr(Simulation, "measure_start", lambda self: None)
    unmeasured = _final_state(tmp_path, mps, "unmeasured")
    assert measured["step"] == unmeasured["step"]
    for key in ("x", "v", "p", "surface"):
        assert np.array_equal(measured[key], unmeasured[key]), key


def _with_pair_counts(tmp_path, mps, monkeypatch, name):
    """The final state of the dam break and the number of pairs of each step's list."""
    from mpsframe.assembly import pipeline
    from mpsframe.core.neighbours import build_skinned_rows as build

    counts = []

    def counting(*args):
        lists = build(*args)
        counts.append(lists[1].shape[0])
        return lists

    monkeypatch.setattr(pipeline, "build_skinned_rows", counting)
    path = mps.write_scene(tmp_path / f"{name}.yaml", DAM_BREAK_3D)
    out = rundir.create_run_dir(tmp_path / name)
    summary = run_simulation(resolve_file(path, []), out, progress=False)
    assert summary["status"] == "completed" and summary["steps"] >= 30
    # the first list is the one the first frame's free surface is measured on, before any
    # step; the first step, from the same state with the same dt, takes it as its own
    assert len(counts) == summary["steps"] + summary["skin_rebuilds"]
    return np.load(out / rundir.FINAL_STATE_FILE), summary, counts


def test_per_particle_skins_change_no_bit(tmp_path, mps, monkeypatch):
    """Each particle's skin follows the fastest fluid within reach of it
    (pipeline.LOCAL_SKIN_FACTOR); the list is shorter, each row in the order of the list
    with the common skin, and no particle outruns its skin: the run is the one with the
    common skin, to the bit.  Where one does, the step's list is rebuilt with the common
    skin, and the run is the same again."""
    from mpsframe.assembly import pipeline

    monkeypatch.setattr(pipeline, "LOCAL_SKIN_FACTOR", None)
    common, s_common, n_common = _with_pair_counts(tmp_path, mps, monkeypatch, "common")
    monkeypatch.setattr(pipeline, "LOCAL_SKIN_FACTOR", 2.0)
    local, s_local, n_local = _with_pair_counts(tmp_path, mps, monkeypatch, "local")
    # one step fell back: the first, from rest, where a corner of the column moves farther
    # than 2 dt^2 g, the common skin itself (the common list has no check to notice)
    assert s_local["skin_rebuilds"] == 1 and s_common["skin_rebuilds"] == 0
    assert len(n_local) == len(n_common) + 1  # the step that fell back built two lists
    # never longer; shorter once the water moves (on the resting lattice no pair lies in a skin)
    assert all(a <= b for a, b in zip(n_local[2:], n_common[1:]))
    assert n_local[-1] < 0.98 * n_common[-1]
    for key in ("x", "v", "p"):
        np.testing.assert_array_equal(local[key], common[key], err_msg=key)
    monkeypatch.setattr(pipeline, "LOCAL_SKIN_FACTOR", 1e-3)  # skins every particle outruns
    short, s_short, n_short = _with_pair_counts(tmp_path, mps, monkeypatch, "short")
    assert s_short["skin_rebuilds"] == s_short["steps"]  # every step fell back
    assert len(n_short) == 2 * len(n_common)
    for key in ("x", "v", "p"):
        np.testing.assert_array_equal(short[key], common[key], err_msg=key)

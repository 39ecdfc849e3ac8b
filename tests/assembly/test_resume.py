"""Continuing a stopped run (mpsframe/assembly/resume.py, ``mpsframe resume``): a run
stopped after a few steps and resumed ends in the same state, with the same gauge
series and snapshot index, as the run that was never stopped; what cannot be
continued is refused with one paragraph.  Tiny collapsing column, a few steps."""
from __future__ import annotations

import csv
import dataclasses
import json
import re

import numpy as np
import pytest

from mpsframe.assembly import rundir
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.resume import ResumeError, load_resume_point
from mpsframe.assembly.run import run_simulation

# a column of 0.2 m x 0.4 m collapsing in a 0.5 m tank: every particle moves
COLLAPSE = {
    "scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.4]}]},
    "numerics": {"courant": 0.2},
    "run": {"end_time": 0.03, "gauge_interval": 0.004},
    "outputs": [{"type": "snapshots_npz", "every_s": 0.01}],
}


def _run(scene, out, **kw):
    out.mkdir()
    return run_simulation(resolve_file(scene), out, progress=False, **kw)


def _resume(out, overrides=(), **kw):
    point = load_resume_point(out)
    return run_simulation(resolve_file(out / rundir.CONFIG_FILE, list(overrides)), out, progress=False,
                          resume=point, **kw)


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


@pytest.fixture
def collapse(mps, tmp_path):
    return mps.write_scene(tmp_path / "collapse.yaml", mps.tiny_scene_dict(**COLLAPSE))


def test_a_resumed_run_ends_where_the_uninterrupted_run_ends(collapse, tmp_path):
    whole = _run(collapse, tmp_path / "whole")
    first = _run(collapse, tmp_path / "split", max_steps=5)
    assert first["status"] == "stopped" and first["steps"] == 5
    second = _resume(tmp_path / "split")

    assert whole["status"] == second["status"] == "completed"
    assert second["steps"] == whole["steps"] > 5
    assert second["t_reached"] == pytest.approx(whole["t_reached"], abs=1e-12)
    with np.load(tmp_path / "whole" / rundir.FINAL_STATE_FILE) as a, np.load(tmp_path / "split" / rundir.FINAL_STATE_FILE) as b:
        assert np.abs(a["x"] - a["x"][0]).max() > 0  # the column did move
        for key in ("x", "v", "p", "type"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-12, err_msg=key)
    # one record: the same gauge rows, plus the stopped segment's closing sample at step 5 (t = 0.010 s, off the 0.004 s grid)
    whole_rows, split_rows = _rows(tmp_path / "whole" / "gauges.csv"), _rows(tmp_path / "split" / "gauges.csv")
    t_split = [float(r[0]) for r in split_rows[1:]]
    assert t_split == sorted(t_split) and len(set(t_split)) == len(t_split)
    extra = [r for r in split_rows if r not in whole_rows]
    assert len(extra) == 1 and float(extra[0][0]) == pytest.approx(first["t_reached"])
    assert [r for r in split_rows if r in whole_rows] == whole_rows
    snaps = lambda d: [float(r[1]) for r in _rows(d / "snapshots" / "index.csv")[1:]]
    assert set(snaps(tmp_path / "whole")) <= set(snaps(tmp_path / "split"))

    segments = second["segments"]
    assert [s["steps"] for s in segments] == [5, whole["steps"] - 5]
    assert segments[0]["t_to"] == pytest.approx(segments[1]["t_from"])
    assert second["solver"]["solves"] == whole["solver"]["solves"]
    assert second["loop_wall_s"] > first["loop_wall_s"]  # summed over segments, as the phase times
    assert second["peak_memory_mib"] == max(s["peak_memory_mib"] for s in segments)  # each its own process
    # each segment's first step (it compiles or loads numba's cache) is kept apart, phase by phase
    assert all(s["first_step_s"] > 0 for s in segments)
    for name, once in second["first_step_phase_s"].items():
        assert once >= first["first_step_phase_s"][name] and once <= second["phase_time_s"][name]
    assert sum(second["first_step_phase_s"].values()) > sum(first["first_step_phase_s"].values())
    assert json.loads((tmp_path / "split" / rundir.SUMMARY_FILE).read_text())["status"] == "completed"


def test_rows_written_after_the_saved_state_are_not_repeated(collapse, tmp_path):
    out = tmp_path / "run"
    first = _run(collapse, out, max_steps=5)
    with open(out / "gauges.csv", "a") as fh:  # a kill between a gauge row and the final state
        fh.write(f"{first['t_reached'] + 0.001!r},0.5,0.5\n")
    _resume(out)
    t = [float(r[0]) for r in _rows(out / "gauges.csv")[1:]]
    assert t == sorted(t) and len(set(t)) == len(t)


def test_end_time_can_be_extended(collapse, tmp_path):
    out = tmp_path / "run"
    _run(collapse, out)
    extended = _resume(out, ["run.end_time=0.04"])
    assert extended["status"] == "completed" and extended["t_reached"] == pytest.approx(0.04)
    assert len(extended["segments"]) == 2
    again = _resume(out, ["run.end_time=0.05"])  # a continuation continues too
    assert [s["t_to"] for s in again["segments"]] == pytest.approx([0.03, 0.04, 0.05])
    assert again["steps"] == sum(s["steps"] for s in again["segments"])


# each was continued before the scene was compared: the fluid change with a summary counting
# fluid the state did not hold, the gauge's with a gauges.csv refusing its new header
@pytest.mark.parametrize("change, named", [
    ("numerics.l0=0.04", "numerics.l0"),
    ("scene.fluid=[{min: [0.0, 0.0], max: [0.1, 0.4]}]", "scene.fluid.0.max"),
    ("scene.gauges.1.position=[0.3]", "scene.gauges.1.position"),
    ("scene.gauges=[]", "scene.gauges"),
    ("scene.gauge_window=3.0", "scene.gauge_window"),
])
def test_a_changed_scene_is_refused(collapse, tmp_path, change, named):
    out = tmp_path / "run"
    _run(collapse, out, max_steps=2)
    before = {f: (out / f).read_bytes() for f in (rundir.CONFIG_FILE, rundir.SUMMARY_FILE, rundir.FINAL_STATE_FILE, "gauges.csv")}
    point = dataclasses.replace(load_resume_point(out), changes=(change,))
    with pytest.raises(ResumeError, match=f"--set {re.escape(change)} changes {re.escape(named)}, which a resumed run keeps"):
        run_simulation(resolve_file(out / rundir.CONFIG_FILE, [change]), out, progress=False, resume=point)
    assert {f: (out / f).read_bytes() for f in before} == before  # nothing was touched
    assert _resume(out)["status"] == "completed"  # and the run can still be continued


def test_the_walls_are_still_compared_where_the_stopped_config_says_nothing(collapse, tmp_path):
    """A run directory whose config predates a key is not refused for it; what the walls
    show is (here the saved config is dropped, as if none could be compared)."""
    out = tmp_path / "run"
    _run(collapse, out, max_steps=2)
    point = dataclasses.replace(load_resume_point(out), config=None)
    with pytest.raises(ResumeError, match="walls"):
        run_simulation(resolve_file(out / rundir.CONFIG_FILE, ["numerics.l0=0.04"]), out, progress=False, resume=point)


def test_report_data_of_a_gauge_may_change_on_resume(collapse, tmp_path):
    out = tmp_path / "run"
    _run(collapse, out, max_steps=2)
    change = "scene.gauges.0.bed=0.0"
    summary = run_simulation(resolve_file(out / rundir.CONFIG_FILE, [change]), out, progress=False,
                             resume=load_resume_point(out, (change,)))
    assert summary["status"] == "completed" and summary["segments"][-1]["changes"] == [change]


def test_cli_resume_and_its_refusals(mps, collapse, tmp_path):
    out = tmp_path / "run"
    r = mps.run_cli("run", collapse, "--out", out, "--max-steps", "3", "--no-progress")
    assert r.returncode == 0, r.stderr
    r = mps.run_cli("resume", out, "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "continuing" in r.stderr
    assert json.loads((out / rundir.SUMMARY_FILE).read_text())["status"] == "completed"

    r = mps.run_cli("resume", out)  # already at end_time
    assert r.returncode == 2
    assert "--end-time" in mps.assert_one_paragraph_error(r.stderr)
    r = mps.run_cli("resume", out, "--end-time", "-1")  # the error names the flag the user typed
    assert r.returncode == 2
    assert "run.end_time (from --end-time -1)" in mps.assert_one_paragraph_error(r.stderr)
    r = mps.run_cli("resume", tmp_path / "nowhere")
    assert r.returncode == 2
    assert "no such run directory" in mps.assert_one_paragraph_error(r.stderr)
    (out / rundir.FINAL_STATE_FILE).unlink()
    r = mps.run_cli("resume", out)
    assert r.returncode == 2
    assert rundir.FINAL_STATE_FILE in mps.assert_one_paragraph_error(r.stderr)


def test_a_failed_run_continues_only_with_a_change(mps, tmp_path):
    """A block thrown upwards leaves the 1 m high domain and fails the run; unchanged it
    cannot be resumed, with scene.domain.remove_outside=true it can, and the segment
    records the change."""
    scene = mps.write_scene(tmp_path / "thrown.yaml", mps.tiny_scene_dict(
        scene={"fluid": [{"min": [0.15, 0.8], "max": [0.35, 0.95], "velocity": [0.0, 3.0]}]},
        run={"end_time": 0.05}))
    out = tmp_path / "run"
    failed = _run(scene, out)
    assert failed["status"] == "failed" and "left the domain" in failed["message"]
    assert "can be let go with scene.domain.remove_outside: true" in failed["message"]  # the way on, named
    with pytest.raises(ResumeError, match="remove_outside"):
        load_resume_point(out)
    change = "scene.domain.remove_outside=true"
    r = mps.run_cli("resume", out, "--set", change, "--no-progress")
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / rundir.SUMMARY_FILE).read_text())
    assert summary["status"] == "completed" and summary["removed_particles"] > 0
    assert [s.get("changes") for s in summary["segments"]] == [None, [change]]
    assert "remove_outside: true" in (out / rundir.CONFIG_FILE).read_text()


def test_an_output_that_fails_to_open_leaves_the_run_as_it_was(mps, collapse, tmp_path):
    """A resume whose output cannot open has not begun: one paragraph, exit 2, the
    summary, saved state and config as the stopped run left them, and nothing new in the
    run directory from the outputs that did open, so a plain resume then continues it."""
    out = tmp_path / "run"
    r = mps.run_cli("run", collapse, "--out", out, "--max-steps", "3", "--no-progress")
    assert r.returncode == 0, r.stderr
    before = {name: (out / name).read_bytes() for name in (rundir.SUMMARY_FILE, rundir.CONFIG_FILE,
                                                              rundir.FINAL_STATE_FILE)}
    entries = sorted(p.relative_to(out) for p in out.rglob("*"))
    # the first output opens (a new vtk/ with its particles.pvd), the second cannot: the
    # file system refuses its folder's name (ENAMETOOLONG)
    r = mps.run_cli("resume", out, "--no-progress", "--set",
                    f"outputs=[{{type: vtk}}, {{type: vtk, directory: {'v' * 300}}}]")
    assert r.returncode == 2
    said = mps.assert_one_paragraph_error(r.stderr.split("\n", 1)[1])  # after the 'continuing' line
    assert said.startswith(f"mpsframe: error: cannot resume {out}: output 'vtk' (outputs.1) failed to open: OSError")
    assert "File name too long" in said
    assert "Nothing of the run was changed" in said
    assert {name: (out / name).read_bytes() for name in before} == before
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == entries  # the opened vtk/ is gone again
    r = mps.run_cli("resume", out, "--no-progress")
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / rundir.SUMMARY_FILE).read_text())
    assert summary["status"] == "completed" and [s["status"] for s in summary["segments"]] == ["stopped", "completed"]


@pytest.fixture(params=["collapse", "inflow"])
def stepped_scene(request, collapse, tmp_path):
    """The collapse, or a dry channel whose inflow (0.45 m/s, 1.8 mm a 4 ms step at
    l0 = 0.02 m) lets its first layer enter during the sixth step."""
    if request.param == "collapse":
        return collapse
    import inflow_scenes

    return inflow_scenes.write(tmp_path / "channel.yaml", inflow_scenes.channel(2, 0.02, velocity=0.45, end_time=0.04))


def test_an_interrupt_inside_a_step_keeps_the_last_whole_step(stepped_scene, tmp_path, monkeypatch):
    """A Ctrl-C that lands inside compiled code comes back from numba as a SystemError
    caused by the KeyboardInterrupt, mid-step: the run is recorded as stopped (not
    failed), its final state is the one after the last whole step, and resuming from it
    ends where the uninterrupted run ends — also when the step had let an inflow's layer
    in."""
    import mpsframe.assembly.run as run_module

    collapse = stepped_scene

    build = run_module.build_simulation

    def build_with_a_trap(res):
        sim = build(res)
        at = next(i for i, p in enumerate(sim.phases) if p.name == "correct")
        correct = sim.phases[at].run

        def correct_then_interrupt(dt):
            correct(dt)  # the positions and velocities are already moved when the signal lands
            if sim.step_index == 5:
                try:
                    raise KeyboardInterrupt
                except KeyboardInterrupt as exc:
                    raise SystemError("<numba dispatcher> returned a result with an exception set") from exc

        sim.phases[at] = dataclasses.replace(sim.phases[at], run=correct_then_interrupt)
        return sim

    whole = _run(collapse, tmp_path / "whole")
    _run(collapse, tmp_path / "five", max_steps=5)
    monkeypatch.setattr(run_module, "build_simulation", build_with_a_trap)
    with pytest.raises(SystemError):
        _run(collapse, tmp_path / "split")
    monkeypatch.setattr(run_module, "build_simulation", build)

    summary = rundir.read_summary(tmp_path / "split")
    assert summary["status"] == "stopped" and summary["stop_reason"] == "interrupt", summary["message"]
    assert summary["steps"] == 5
    with np.load(tmp_path / "five" / rundir.FINAL_STATE_FILE) as a, np.load(tmp_path / "split" / rundir.FINAL_STATE_FILE) as b:
        assert int(b["step"]) == 5 and float(b["t"]) == pytest.approx(float(a["t"]), abs=1e-15)
        for key in ("x", "v", "p", "type") + (("inflow",) if "inflow" in a.files else ()):
            np.testing.assert_array_equal(b[key], a[key], err_msg=key)
    second = _resume(tmp_path / "split")
    assert second["status"] == "completed" and second["steps"] == whole["steps"]
    assert second.get("injected_particles", 0) == whole.get("injected_particles", 0)
    if collapse.name == "channel.yaml":  # one layer of 5 entered, in the interrupted step
        assert whole["injected_particles"] == 5 and summary["injected_particles"] == 0
        assert summary["inflow_particles"] == {"inlet": 0} and second["inflow_particles"] == {"inlet": 5}
    with np.load(tmp_path / "whole" / rundir.FINAL_STATE_FILE) as a, np.load(tmp_path / "split" / rundir.FINAL_STATE_FILE) as b:
        for key in ("x", "v", "p"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-12, err_msg=key)

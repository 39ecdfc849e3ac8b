"""The time-loop driver (mpsframe/assembly/run.py): run-directory files and their
columns/keys, schedules (landing on every_s times, every_steps, first and last frame),
field selection per sink, gauges measured only when due, stop by max_steps / request,
and a forced step failure.  Plumbing only: tiny scenes, a few steps, no physics."""
from __future__ import annotations

import csv
import errno
import json
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from mpsframe.assembly import rundir
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation
from mpsframe.assembly.stop import StopRequest
from mpsframe.sinks.base import Sink, SinkParams
from mpsframe.sinks.registry import SINKS

SUMMARY_KEYS = {
    "status", "message", "end_time", "t_reached", "steps", "wall_time_s", "startup_s", "first_step_s",
    "compile_time_s", "particles", "particle_steps_per_s", "phase_time_s", "peak_memory_mib", "solver", "sinks", "stages", "machine",
}
NPZ_KEYS = {"t", "step", "x", "v", "p", "type", "surface"}
SNAPSHOT_KEYS = NPZ_KEYS | {"n"}
RECORDED: dict[str, list] = {}


class RecorderParams(SinkParams):
    fields: list[str] = ["p"]
    key: str = "default"


@SINKS.register
class Recorder(Sink):
    """Test sink: keeps (t, step, field names, read-only flags) of every frame."""

    name: ClassVar[str] = "test_recorder"
    Params: ClassVar[type] = RecorderParams

    def fields_wanted(self):
        return frozenset(self.params.fields)

    def open(self, run):
        self.rows = RECORDED.setdefault(self.params.key, [])
        self.info = run

    def write(self, frame):
        flags = [not a.flags.writeable for a in frame.fields.values()]
        self.rows.append((frame.t, frame.step, sorted(frame.fields), all(flags)))

    def close(self, summary):
        self.rows.append(("closed", summary["status"] if summary else None))


def _run(tmp_path, mps, name="run", overrides=(), **kw):
    path = mps.write_scene(tmp_path / f"{name}.yaml", mps.tiny_scene_dict())
    res = resolve_file(path, list(overrides))
    out = rundir.create_run_dir(tmp_path / name)
    summary = run_simulation(res, out, progress=False, **kw)
    return res, out, summary


def _rows(path: Path) -> list[list[str]]:
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_tiny_run_writes_every_file(tmp_path, mps):
    res, out, summary = _run(tmp_path, mps, overrides=["outputs=[{type: snapshots_npz, every_s: 0.004}]"])
    assert summary["status"] == "completed"
    assert sorted(p.name for p in out.iterdir()) == [
        "config.resolved.yaml", "final_state.npz", "gauges.csv", "snapshots", "summary.json"]
    # gauges.csv: header and one row per gauge_interval, first at start_time, last at end_time
    rows = _rows(out / "gauges.csv")
    assert rows[0] == ["t_s", "mid", "left"]
    t = [float(r[0]) for r in rows[1:]]
    assert t == pytest.approx([0.0, 0.004, 0.008, 0.01], abs=1e-12)
    assert all(len(r) == 3 and float(r[1]) >= 0 for r in rows[1:])
    # snapshots: index columns, files with the documented keys
    index = _rows(out / "snapshots" / "index.csv")
    assert index[0] == ["step", "t_s", "file"]
    assert [r[2] for r in index[1:]] == [f"frame_{int(r[0]):08d}.npz" for r in index[1:]]
    assert [float(r[1]) for r in index[1:]] == pytest.approx([0.0, 0.004, 0.008, 0.01], abs=1e-12)
    n = sum(summary["particles"].values())
    n0 = build_simulation(res).ctx.n0
    for r in index[1:]:
        with np.load(out / "snapshots" / r[2]) as z:
            assert set(z.files) == SNAPSHOT_KEYS
            assert int(z["step"]) == int(r[0]) and float(z["t"]) == pytest.approx(float(r[1]))
            assert z["x"].shape == (n, 2) and z["type"].dtype == np.int8 and z["surface"].dtype == bool
            # from the first frame on, before any step: the block's top layer is its free
            # surface, the layers under it are not, and n is the lattice's n0 inside it
            fluid = z["type"] == 0
            y = z["x"][fluid, 1]
            top = y > y.max() - 0.5 * res.config.numerics.l0
            assert z["surface"][fluid][top].all() and not z["surface"][fluid][y < y.max() - 2.5 * res.config.numerics.l0].any()
            assert np.median(z["n"][fluid][~z["surface"][fluid]]) == pytest.approx(n0, rel=0.01)
    with np.load(out / "final_state.npz") as z:
        assert set(z.files) == NPZ_KEYS | {"summary"}  # the summary that belongs to this state
        assert json.loads(str(z["summary"]))["steps"] == summary["steps"]
        assert int(z["step"]) == summary["steps"] and float(z["t"]) == pytest.approx(0.01)
    # summary.json: the documented keys, matching what the run returned
    js = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(js)
    assert js["status"] == "completed" and js["steps"] == summary["steps"] == 5
    assert js["t_reached"] == pytest.approx(0.01)
    assert set(js["particles"]) == {"fluid", "wall", "dummy"} and js["particles"]["fluid"] == 100
    assert "ppe_solve" in js["phase_time_s"] and all(v >= 0 for v in js["phase_time_s"].values())
    # the first step's share of each phase: part of it, the same phases, within the step's own wall time
    once = js["first_step_phase_s"]
    assert set(once) == set(js["phase_time_s"])
    assert all(0 <= once[k] <= js["phase_time_s"][k] for k in once)
    assert 0 < sum(once.values()) <= js["first_step_s"]
    # MiB of this process (numpy and numba alone take tens), not KiB or bytes misread
    assert 20.0 < js["peak_memory_mib"] < 24 * 1024
    assert js["stages"] == {k: s.name for k, s in res.stages.items()}
    assert js["sinks"]["gauges_csv"]["written"] == 4 and js["sinks"]["snapshots_npz"]["written"] == 4
    assert js["sinks"]["gauges_csv"]["outputs"] == [str(out / "gauges.csv")]
    assert {"written", "dropped", "write_time_s", "outputs"} <= set(js["sinks"]["snapshots_npz"])
    assert {"cpu_count", "numba_threads", "platform", "python", "numba"} <= set(js["machine"])
    import numba

    assert js["machine"]["numba_threads"] == numba.get_num_threads()
    assert js["solver"]["solves"] == 5
    assert js["first_step_s"] > 0 and js["startup_s"] > 0
    # config.resolved.yaml: the resolved config, reloadable
    again = resolve_file(out / "config.resolved.yaml")
    assert again.as_dict() == res.as_dict()


def test_time_schedules_land_exactly_and_step_schedules(tmp_path, mps):
    RECORDED.clear()
    outs = ("outputs=[{type: test_recorder, every_s: 0.003, key: time, fields: [x, gauges]},"
            " {type: test_recorder, every_steps: 2, key: steps, fields: [p, surface]},"
            " {type: test_recorder, key: default_schedule, fields: [v]}]")
    _, _, summary = _run(tmp_path, mps, overrides=[outs])
    timed = [r for r in RECORDED["time"] if r[0] != "closed"]
    assert [r[0] for r in timed] == pytest.approx([0.0, 0.003, 0.006, 0.009, 0.01], abs=1e-12)
    assert all(r[2] == ["gauges", "x"] and r[3] for r in timed)  # only the wanted fields, read-only
    stepped = [r for r in RECORDED["steps"] if r[0] != "closed"]
    assert [r[1] for r in stepped][:2] == [0, 2]
    assert stepped[-1][1] == summary["steps"]  # last frame at the final time
    assert all(r[2] == ["p", "surface"] for r in stepped)
    default = [r[0] for r in RECORDED["default_schedule"] if r[0] != "closed"]
    assert default == pytest.approx([0.0, 0.004, 0.008, 0.01], abs=1e-12)  # run.gauge_interval
    for key in ("time", "steps", "default_schedule"):
        assert RECORDED[key][-1] == ("closed", "completed")


def test_gauges_measured_only_when_due(tmp_path, mps, monkeypatch):
    import mpsframe.core.gauges as gauges

    calls = []
    real = gauges.measure_depths
    monkeypatch.setattr(gauges, "measure_depths", lambda *a: (calls.append(1), real(*a))[1])
    _, _, summary = _run(tmp_path, mps)
    assert summary["steps"] == 5
    assert len(calls) == 4  # t = 0, 0.004, 0.008, 0.01; not every step


def test_max_steps_stops_and_records(tmp_path, mps):
    res, out, summary = _run(tmp_path, mps, overrides=["run.end_time=1.0"], max_steps=3)
    assert summary["status"] == "stopped" and summary["stop_reason"] == "max_steps"
    assert summary["steps"] == 3 and "max_steps = 3" in summary["message"]
    js = rundir.read_summary(out)
    assert js["status"] == "stopped" and js["t_reached"] == pytest.approx(0.006)
    rows = _rows(out / "gauges.csv")
    assert float(rows[-1][0]) == pytest.approx(0.006)  # the final frame, off the schedule
    with np.load(out / "final_state.npz") as z:
        assert int(z["step"]) == 3


def test_stop_request_finishes_the_step_and_closes_sinks(tmp_path, mps):
    RECORDED.clear()
    stop = StopRequest()

    def after(sim):
        if sim.step_index == 2:
            stop.set()

    _, out, summary = _run(tmp_path, mps, overrides=["run.end_time=1.0", "outputs=[{type: test_recorder, key: stop}]"],
                           stop=stop, on_step=after)
    assert summary["status"] == "stopped" and summary["steps"] == 2
    assert RECORDED["stop"][-1] == ("closed", "stopped")
    assert RECORDED["stop"][-2][1] == 2  # a last frame at the stop time
    assert rundir.read_summary(out)["status"] == "stopped"


def test_step_failure_is_recorded(tmp_path, mps):
    _, out, summary = _run(tmp_path, mps, overrides=["numerics.stages.solver={type: cg, maxiter: 1}"])
    assert summary["status"] == "failed" and summary["stop_reason"] == "step_failure"
    msg = summary["message"]
    assert msg.startswith("the run stopped at step 1 (t = 0 s") and "phase 'solver' (stage 'cg')" in msg
    assert "did not converge" in msg
    js = rundir.read_summary(out)
    assert js["status"] == "failed" and js["steps"] == 0
    assert _rows(out / "gauges.csv")[1][0] == "0"  # the frame at start_time was written
    assert (out / "final_state.npz").is_file()


def _full_disk(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_state_that_cannot_be_saved_fails_the_run_and_the_summary_says_so(tmp_path, mps, monkeypatch):
    """A full disk at the end: the OSError of the final state escaped before summary.json
    was written, which kept saying 'running' at step 0, and the CLI called it bad input."""
    monkeypatch.setattr(rundir, "write_final_state", _full_disk)
    _, out, summary = _run(tmp_path, mps)
    assert summary["status"] == "failed" and summary["stop_reason"] == "output_failure"
    assert "the state at step 5, t = 0.01 s could not be saved (No space left on device)" in summary["message"]
    js = rundir.read_summary(out)
    assert js["status"] == "failed" and js["steps"] == 5 and js["message"] == summary["message"]


def test_a_checkpoint_that_cannot_be_written_stops_the_run_as_a_failed_output(tmp_path, mps, monkeypatch):
    monkeypatch.setattr(rundir, "write_final_state", _full_disk)
    _, out, summary = _run(tmp_path, mps, overrides=["run.end_time=1.0", "run.checkpoint_every_wall_s=1e-6"])
    assert summary["status"] == "failed" and summary["stop_reason"] == "output_failure"
    assert summary["message"].startswith("the checkpoint at step 1, t = 0.002 s could not be written: "
                                         "No space left on device")
    assert "(also: the state at step 1" in summary["message"]
    assert rundir.read_summary(out)["steps"] == 1


def test_a_summary_that_cannot_be_written_is_reported_from_memory(tmp_path, mps, monkeypatch):
    write_summary = rundir.write_summary

    def full_at_the_end(run_dir, summary):
        if summary["status"] != "running":
            _full_disk()
        write_summary(run_dir, summary)

    monkeypatch.setattr(rundir, "write_summary", full_at_the_end)
    _, out, summary = _run(tmp_path, mps)
    assert summary["status"] == "failed" and summary["stop_reason"] == "output_failure"
    assert summary["message"].endswith("(also: summary.json could not be written: No space left on device)")
    assert rundir.read_summary(out)["status"] == "running"  # the last one it could write


def test_run_info_handed_to_sinks(tmp_path, mps):
    RECORDED.clear()
    captured = {}
    orig = Recorder.open

    def spy(self, run):
        captured["info"] = run
        orig(self, run)

    Recorder.open = spy
    try:
        changes = {"scene": {"gauges": [{"name": "g4", "position": [0.25], "reference": "cadam_triangular_sill:G4"}]}}
        path = mps.write_scene(tmp_path / "ref.yaml", mps.tiny_scene_dict(**changes, outputs=[{"type": "test_recorder", "key": "info"}]))
        res = resolve_file(path)
        run_simulation(res, rundir.create_run_dir(tmp_path / "ri"), progress=False, max_steps=1)
    finally:
        Recorder.open = orig
    info = captured["info"]
    assert info.dim == 2 and info.gauge_names == ("g4",) and info.gauge_positions == ((0.25,),)
    assert info.particle_counts["fluid"] == 100 and info.n_particles == sum(info.particle_counts.values())
    t, h = info.gauge_references["g4"]
    assert len(t) == len(h) > 10
    assert info.end_time == pytest.approx(0.01) and info.config["scene"]["name"] == "tiny"


@pytest.mark.parametrize("have_mib, warned", [(50.0, True), (1.0e7, False)])
def test_a_run_that_may_not_fit_in_memory_says_so_before_its_first_step(tmp_path, mps, monkeypatch, have_mib, warned):
    import io

    from mpsframe.assembly import run as run_module

    monkeypatch.setattr(run_module, "memory_for_this_run_mib", lambda: have_mib)
    stream = io.StringIO()
    _, _, summary = _run(tmp_path, mps, stream=stream)
    assert summary["status"] == "completed"  # a warning, not a refusal
    text = " ".join(stream.getvalue().split())
    assert ("this machine has 50 MiB for it: it may be killed for lack of memory" in text) is warned, text


def test_the_memory_this_machine_has_for_a_run_is_read():
    from mpsframe.assembly.memory import memory_for_this_run_mib

    have = memory_for_this_run_mib()
    if not Path("/proc/meminfo").exists():
        assert have is None
    else:  # at least what this process holds already, at most a large server's memory
        assert 20.0 < have < 16 * 1024 * 1024

"""The ``mpsframe`` commands end to end: run (subprocess: default run directory, --set
recorded, summary table; SIGINT mid-run -> 130 with closed files), run in-process (step
failure -> 3 with step/time/phase, SIGTERM -> 143, status lines), check (counts match the
lattice), stages / info / schema, and the registered report/replay/export commands."""
from __future__ import annotations

import csv
import json
import re
import signal
import time

import numpy as np
import pytest
import yaml

from mpsframe import cli
from mpsframe.config import load_config
from mpsframe.geometry.lattice import build_particles
from mpsframe.stages.registry import REGISTRIES

SIGNAL_SINK = '''
import os, signal
from typing import ClassVar
from mpsframe.sinks.base import Sink, SinkParams
from mpsframe.sinks.registry import SINKS

class P(SinkParams):
    at_frame: int = 2

@SINKS.register
class SendSigterm(Sink):
    """Test sink: sends SIGTERM to its own process at the given frame."""
    name: ClassVar[str] = "test_send_sigterm"
    Params: ClassVar[type] = P
    wants: ClassVar[frozenset] = frozenset({"p"})
    def open(self, run): self.k = 0
    def write(self, frame):
        self.k += 1
        if self.k == self.params.at_frame:
            os.kill(os.getpid(), signal.SIGTERM)
    def close(self, summary): pass
'''


def lattice_counts(path, overrides=()):
    cfg, _, _ = load_config(path, overrides)
    n = cfg.numerics
    return build_particles(cfg.scene, n.l0, n.wall_layers, n.dummy_layers).counts()


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


# -- subprocess runs ---------------------------------------------------------------------------
def test_run_subprocess_default_dir_and_set(tmp_path, mps, tiny_scene):
    r = mps.run_cli("run", tiny_scene, "--set", "numerics.l0=0.04", "--no-progress", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    (out,) = list((tmp_path / "runs").iterdir())
    assert re.fullmatch(r"tiny-\d{8}-\d{6}", out.name)
    resolved = yaml.safe_load((out / "config.resolved.yaml").read_text())
    assert resolved["numerics"]["l0"] == 0.04
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["particles"] == lattice_counts(tiny_scene, ["numerics.l0=0.04"])
    assert summary["particles"] != lattice_counts(tiny_scene)
    for text in ("run completed", "particles", "phases", "ppe_solve", "solver", "gauges_csv", f"runs/{out.name}"):
        assert text in r.stdout
    assert "Traceback" not in r.stderr


def _samples(out, at_least, proc, seconds=240):
    """Wait until the run in ``out`` has written ``at_least`` gauge samples: it is stepping."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and proc.poll() is None:
        g = out / "gauges.csv"
        if g.is_file() and len(g.read_text().splitlines()) >= 1 + at_least:
            return
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()


# SIGHUP: the terminal closed; before, it killed the run where it stood, its recordings open
@pytest.mark.parametrize("name, code", [("SIGINT", 130), ("SIGHUP", 129)])
def test_a_signal_mid_run(tmp_path, mps, scene_factory, name, code):
    scene = scene_factory("long", run={"end_time": 10.0, "gauge_interval": 0.002})
    out = tmp_path / "out"
    # started as from a terminal: with SIGHUP at its default, where this test process may
    # have it ignored (a suite started under nohup)
    proc = mps.popen_cli("run", scene, "--out", out, "--no-progress", cwd=tmp_path,
                         preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_DFL))
    try:
        _samples(out, 3, proc)
        proc.send_signal(getattr(signal, name))
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "stopped" and summary["stop_reason"] == f"signal {name}"
    assert 0 < summary["t_reached"] < 10.0 and summary["steps"] >= 2
    rows = _csv(out / "gauges.csv")
    assert rows[0] == ["t_s", "mid", "left"] and all(len(r) == 3 for r in rows)
    assert float(rows[-1][0]) == pytest.approx(summary["t_reached"])  # last frame at the stop time
    with np.load(out / "final_state.npz") as z:
        assert int(z["step"]) == summary["steps"]
    assert str(out) in stderr and name in stderr
    assert "run stopped" in stdout


def _ignore_sighup_and_sigint():
    for s in (signal.SIGHUP, signal.SIGINT):
        signal.signal(s, signal.SIG_IGN)


def test_a_run_started_under_nohup_ignores_sighup(tmp_path, mps, scene_factory):
    """nohup starts a run with SIGHUP ignored: it must stay so, not turn into a stop.
    Ctrl-C is taken even where it came ignored, as in a pytest-xdist worker's child or a
    job a script put in the background (with SIGINT kept ignored the run went on to a
    splash leaving the domain)."""
    scene = scene_factory("long", run={"end_time": 10.0, "gauge_interval": 0.002})
    out = tmp_path / "out"
    proc = mps.popen_cli("run", scene, "--out", out, "--no-progress", cwd=tmp_path,
                         preexec_fn=_ignore_sighup_and_sigint)
    try:
        _samples(out, 3, proc)
        proc.send_signal(signal.SIGHUP)
        rows = len((out / "gauges.csv").read_text().splitlines())
        _samples(out, rows + 3, proc)  # still stepping
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert json.loads((out / "summary.json").read_text())["stop_reason"] == "signal SIGINT"


def test_help_lists_all_commands(mps):
    r = mps.run_cli("--help")
    assert r.returncode == 0
    for c in ("run", "check", "stages", "info", "schema", "report", "replay", "export"):
        assert c in r.stdout


# -- in-process runs ---------------------------------------------------------------------------
@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version_names_mpsframe_and_its_main_dependencies(capsys, flag):
    from importlib import metadata

    import mpsframe

    with pytest.raises(SystemExit) as stop:
        cli.main([flag])
    out = " ".join(capsys.readouterr().out.split())
    assert stop.value.code == 0
    assert mpsframe.__version__ == metadata.version("mpsframe")  # the package and its metadata agree
    assert out.startswith(f"mpsframe {mpsframe.__version__} (Python ")
    assert f"numba {metadata.version('numba')}" in out and f"pyamg {metadata.version('pyamg')}" in out


def test_step_failure_exit_3(tmp_path, capsys, mps, tiny_scene):
    out = tmp_path / "fail"
    code = cli.main(["run", str(tiny_scene), "--out", str(out), "--set", "numerics.stages.solver={type: cg, maxiter: 1}"])
    cap = capsys.readouterr()
    assert code == 3
    err = " ".join(cap.err.split())
    assert "mpsframe: error: the run stopped at step 1 (t = 0 s" in err
    assert "in phase 'solver' (stage 'cg')" in err and str(out) in err
    assert "Traceback" not in cap.err
    assert "run failed" in cap.out
    assert json.loads((out / "summary.json").read_text())["status"] == "failed"
    assert (out / "final_state.npz").is_file() and (out / "gauges.csv").is_file()


@pytest.mark.parametrize("existing", [False, True])
def test_an_output_that_cannot_open_keeps_nothing(tmp_path, capsys, tiny_scene, existing):
    """An output that fails to open before the first step: one paragraph naming its key,
    exit 2, and the run directory gone (or, given empty with --out, empty again)."""
    out = tmp_path / "run"
    if existing:
        out.mkdir()
    # a folder inside the run directory whose name the file system refuses (ENAMETOOLONG)
    outputs = f"[{{type: snapshots_npz}}, {{type: vtk, directory: {'v' * 300}}}]"
    code = cli.main(["run", str(tiny_scene), "--out", str(out), "--no-progress", "--set", f"outputs={outputs}"])
    cap = capsys.readouterr()
    assert code == 2 and cap.out == ""
    err = " ".join(cap.err.split())
    assert "mpsframe: error: output 'vtk' (outputs.1) failed to open: OSError" in err and "File name too long" in err
    assert "the run did not start; nothing was kept" in err and "Traceback" not in cap.err
    assert (list(out.iterdir()) == []) if existing else not out.exists()


def test_sigterm_exit_143(tmp_path, capsys, mps):
    plugin = tmp_path / "sigterm_sink.py"
    plugin.write_text(SIGNAL_SINK)
    scene = mps.write_scene(tmp_path / "term.yaml", mps.tiny_scene_dict(
        run={"end_time": 1.0}, plugins=[str(plugin)], outputs=[{"type": "test_send_sigterm", "every_steps": 1}]))
    out = tmp_path / "term"
    previous = signal.getsignal(signal.SIGTERM)
    code = cli.main(["run", str(scene), "--out", str(out)])
    assert signal.getsignal(signal.SIGTERM) == previous  # handlers restored
    cap = capsys.readouterr()
    assert code == 143, cap.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "stopped" and summary["stop_reason"] == "signal SIGTERM"
    assert 1 <= summary["steps"] < 10
    assert summary["sinks"]["test_send_sigterm"]["written"] >= 2
    assert str(out) in cap.err


def test_status_lines_without_tty(tmp_path, capsys, monkeypatch, mps, tiny_scene):
    import mpsframe.assembly.progress as progress

    monkeypatch.setattr(progress, "STATUS_EVERY_S", 0.0)
    assert cli.main(["run", str(tiny_scene), "--out", str(tmp_path / "s")]) == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("mpsframe: t = ")]
    assert lines and all("steps/s" in ln and "ETA" in ln for ln in lines)


# -- check, stages, info, schema -------------------------------------------------------------------
@pytest.mark.parametrize("overrides", [[], ["numerics.l0=0.04"]])
def test_check_counts_match_lattice(capsys, tiny_scene, overrides):
    argv = ["check", str(tiny_scene)] + [a for o in overrides for a in ("--set", o)]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    m = re.search(r"fluid (\d+), wall (\d+), dummy (\d+) \(total (\d+)\)", out)
    c = lattice_counts(tiny_scene, overrides)
    assert (int(m[1]), int(m[2]), int(m[3])) == (c["fluid"], c["wall"], c["dummy"])
    assert int(m[4]) == sum(c.values())
    for text in ("is valid", "n0 = ", "n0_lap = ", "lambda = ", "dt = 0.002 s",
                 "phases", "neighbours -> ", "ppe_solve", "gauges", "mid", "gauges_csv (added", "memory",
                 "MiB", "kernel       ", "state      final_state.npz (about ", "every 600 s of wall time"):
        assert text in out, text


def test_check_prints_points_without_binary_noise(capsys, tmp_path, mps):
    """A domain edge or gauge given as a sum (1.2 - 0.1 is 1.0999999999999999 in binary)
    is printed as the number the user meant."""
    scene = mps.tiny_scene_dict()
    scene["scene"]["domain"]["max"] = [0.5, 1.2 - 0.1]
    scene["scene"]["gauges"][0]["position"] = [0.1 + 0.2]
    path = mps.write_scene(tmp_path / "sums.yaml", scene)
    assert cli.main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "domain [0, 0] .. [0.5, 1.1] m" in out and "at [0.3] m" in out, out
    assert "0000000" not in out and "9999999" not in out, out


def test_stages_lists_all_builtins_with_parameters(capsys):
    assert cli.main(["stages"]) == 0
    out = capsys.readouterr().out
    for kind, reg in REGISTRIES.items():
        assert f"{kind}:" in out
        for e in reg.entries():
            if e.origin == "built-in":
                assert f"  {e.name}  [built-in]" in out
    assert "sink:" in out and "gauges_csv  [built-in]" in out and "snapshots_npz  [built-in]" in out
    assert "rtol: float = " in out and "  -- " in out
    assert "every_s: " in out
    assert cli.main(["stages", "solver"]) == 0
    only = capsys.readouterr().out
    assert only.startswith("solver:") and "kernel:" not in only


def test_stages_unknown_kind(capsys, mps):
    assert cli.main(["stages", "nope"]) == 2
    assert "valid: kernel, free_surface" in mps.assert_one_paragraph_error(capsys.readouterr().err)


def test_info_prints_docs_and_schema(capsys, mps):
    assert cli.main(["info", "solver.cg"]) == 0
    out = capsys.readouterr().out
    assert "solver.cg  [built-in]" in out and "maxiter: int = " in out
    assert '"properties"' in out
    assert cli.main(["info", "sink.snapshots_npz"]) == 0
    assert "index.csv" in capsys.readouterr().out
    assert cli.main(["info", "kernel.nope"]) == 2
    assert "unknown kernel type 'nope'" in mps.assert_one_paragraph_error(capsys.readouterr().err)


def test_schema_is_json(capsys):
    assert cli.main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert {"scene", "numerics", "run", "outputs"} <= set(schema["properties"])


def test_max_steps_flag_then_report(tmp_path, capsys, tiny_scene):
    out = tmp_path / "ms"
    code = cli.main(["run", str(tiny_scene), "--out", str(out), "--max-steps", "3",
                     "--set", "outputs=[{type: snapshots_npz, every_s: 0.002}]"])
    assert code == 0
    assert yaml.safe_load((out / "config.resolved.yaml").read_text())["run"]["max_steps"] == 3
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "stopped" and summary["stop_reason"] == "max_steps" and summary["steps"] == 3
    assert len(_csv(out / "snapshots" / "index.csv")) == 1 + 4  # steps 0..3
    capsys.readouterr()
    assert cli.main(["report", str(out), "--out", str(tmp_path / "rep"), "-q"]) == 0  # the report reads it
    assert (tmp_path / "rep" / "metrics.md").is_file()


def test_check_and_run_say_what_the_lattice_changes(capsys, scene_factory, tmp_path, mps):
    """A fluid box that is not whole layers of l0 is named with its volume error, and a
    step whose top is not on a cell face with where its wall acts; the tiny scene has
    neither."""
    whole = scene_factory("whole")
    assert cli.main(["check", str(whole)]) == 0
    out = capsys.readouterr().out
    assert "fill       every fluid box is whole layers of l0" in out
    assert "snap       every axis-aligned solid face acts within 0.1 l0" in out
    cfg = yaml.safe_load(whole.read_text())
    l0 = cfg["numerics"]["l0"]
    box = cfg["scene"]["fluid"][0]
    box["max"][-1] = box["min"][-1] + 4.5 * l0  # four and a half layers: the lattice holds 4
    cfg["scene"]["solids"].append({"type": "box", "min": [0.2, -0.1], "max": [0.3, 2.3 * l0]})
    changed = mps.write_scene(tmp_path / "changed.yaml", cfg)
    assert cli.main(["check", str(changed)]) == 0
    out = capsys.readouterr().out
    ratio = 4.0 / 4.5 - 1.0
    assert "fill       fluid[0]" in out and f"{100 * ratio:+.1f} % of its volume" in out, out
    assert f"snap       solids[1] face y = {2.3 * l0:g} m acts at {2 * l0:.4g} m on the lattice" in out, out
    assert cli.main(["run", str(changed), "--out", str(tmp_path / "changed_run"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "mpsframe: note: fluid[0]" in err and "mpsframe: note: solids[1] face y" in err, err
    assert "(fill: volume fills the top layer in part)" in out
    box["fill"] = "volume"  # the fifth layer at half its sites: the volume is held, and check says how
    by_volume = mps.write_scene(tmp_path / "by_volume.yaml", cfg)
    assert cli.main(["check", str(by_volume)]) == 0
    out = capsys.readouterr().out
    assert "holds" in out and "layers of l0 and its top layer at 50 % of its sites (fill: volume)" in out, out
    assert "+0.0 % of its volume" in out or "-0.0 % of its volume" in out, out


@pytest.mark.parametrize("value", ["0", "-1", "two"])
def test_a_thread_count_numba_cannot_take_is_one_paragraph(mps, tiny_scene, value):
    """NUMBA_NUM_THREADS=0 stopped numba's import with a traceback; a word made numba print
    its parser's traceback as a warning."""
    r = mps.run_cli("check", tiny_scene, env={"NUMBA_NUM_THREADS": value})
    assert r.returncode == 2
    assert f"NUMBA_NUM_THREADS={value} in the environment" in mps.assert_one_paragraph_error(r.stderr)

"""tools/bench_skin.py: from a stopped run's state, the steps run each way; at r* the
phases read fewer pairs than the common skin's list holds, and a skin per particle
lists no more pairs than the common one."""
from __future__ import annotations

import json
import subprocess
import sys

from mpsframe.assembly import rundir
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation


def test_times_each_way_from_a_saved_state(tmp_path, mps):
    config = mps.write_scene(tmp_path / "tiny.yaml", mps.tiny_scene_dict())
    out_dir = rundir.create_run_dir(tmp_path / "run")
    summary = run_simulation(resolve_file(config, []), out_dir, progress=False, max_steps=3)
    assert summary["status"] == "stopped"
    out = tmp_path / "bench.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "bench_skin.py"), str(out_dir),
                           "--steps", "3", "--repeats", "1", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["results"]
    assert [r["way"] for r in rows] == ["one common skin", "common skin, pairs at r*", "a skin per particle"]
    kept, dropped, local = rows
    assert kept["pairs_at_r_star"] == kept["pairs_with_skin"]  # the same list
    assert "pairs_at_r_star" in dropped["phase_ms_per_step"] and all(r["steps_per_s"] > 0 for r in rows)
    assert local["pairs_with_skin"] <= kept["pairs_with_skin"] and local["skin_rebuilds"] >= 0

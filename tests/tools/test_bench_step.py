"""tools/bench_step.py: the ms per step of each phase for variants of one scene; a
variant's overrides are ';'-separated, so a YAML value with commas is one override, and a
bad variant is refused before any runs, with nothing written."""
from __future__ import annotations

import json
import subprocess
import sys


def _bench(mps, tmp_path, *variants, steps="2", extra=()):
    config = mps.write_scene(tmp_path / "tiny.yaml", mps.tiny_scene_dict())
    out = tmp_path / "bench.json"
    argv = [sys.executable, str(mps.REPO / "tools" / "bench_step.py"), str(config), "--steps", steps, "--warmup", "1",
            "--out", str(out), *extra]
    for v in variants:
        argv += ["--variant", v]
    return subprocess.run(argv, capture_output=True, text=True, timeout=600, cwd=tmp_path), out


def test_a_variant_may_set_a_section_whose_value_holds_commas(tmp_path, mps):
    proc, out = _bench(mps, tmp_path, "numerics.stages.ppe_source={type: mixed, gamma: 0.0}",
                       "numerics.stages.ppe_source={type: ecs, gamma_min: 0.0}; run.end_time=0.5")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["results"]
    assert [r["overrides"] for r in rows] == [["numerics.stages.ppe_source={type: mixed, gamma: 0.0}"],
                                              ["numerics.stages.ppe_source={type: ecs, gamma_min: 0.0}", "run.end_time=0.5"]]
    assert all(r["steps"] == 2 and r["steps_per_s"] > 0 and "ppe_source" in r["phase_ms_per_step"] for r in rows)


def test_a_bad_variant_is_refused_before_any_runs(tmp_path, mps):
    proc, out = _bench(mps, tmp_path, "numerics.stages.solver.type=cg", "numerics.stages.ppe_source={type: ecz}")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "ecz" in proc.stderr
    assert not out.exists()


def test_rounds_take_each_variants_steps_in_blocks_in_turn(tmp_path, mps):
    """--rounds 3 of 7 steps: blocks of 3, 2 and 2 steps for each variant, every one
    timed, and each block's rate set against variant 0's of the same round."""
    proc, out = _bench(mps, tmp_path, "", "numerics.stages.solver.rtol=1.0e-6", steps="7",
                       extra=("--rounds", "3"))
    assert proc.returncode == 0, proc.stderr
    payload = json.loads(out.read_text())
    assert payload["rounds"] == 3
    first, second = payload["results"]
    assert first["steps"] == second["steps"] == 7
    assert len(first["block_steps_per_s"]) == len(second["block_steps_per_s"]) == 3
    assert first["block_rate_over_variant_0"] == [1.0, 1.0, 1.0]
    assert second["block_rate_over_variant_0"] == [
        b / a for a, b in zip(first["block_steps_per_s"], second["block_steps_per_s"])]
    assert "rate / variant 0" in proc.stdout


def test_more_rounds_than_steps_is_refused(tmp_path, mps):
    proc, out = _bench(mps, tmp_path, "", extra=("--rounds", "3"))
    assert proc.returncode == 2 and "--rounds 3" in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()

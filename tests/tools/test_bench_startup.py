"""tools/bench_startup.py refuses a variant whose overrides the config refuses (as the
other study tools do, tools/study_output.py), and fewer than one round, before any run,
with nothing written (exit 2)."""
from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.parametrize("extra, message", [
    (["--variant", "run.compile_ahead=false; l0"], "--set 'l0' must look like key.path=value"),
    (["--variant", "numerics.l00=0.05"], "numerics.l00 (from --set 'numerics.l00=0.05'): unknown key"),
    (["--rounds", "0"], "--rounds must be at least 1"),
])
def test_a_bad_request_is_refused_before_any_run(tmp_path, mps, extra, message):
    out = tmp_path / "bench.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "bench_startup.py"), "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert not out.exists()

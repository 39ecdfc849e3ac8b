"""tools/bench_hydrograph.py: a row per record length with both ways timed, and the
volume both ways agree on (the tool refuses to time two answers that differ)."""
from __future__ import annotations

import json
import subprocess
import sys


def test_times_both_ways_for_each_record_length(tmp_path, mps):
    out = tmp_path / "bench.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "bench_hydrograph.py"), "--points", "10", "500",
                           "--calls", "20", "--out", str(out)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["rows"]
    assert [r["points"] for r in rows] == [10, 500]
    assert all(r[k] > 0 for r in rows for k in ("rate_at_us", "rate_list_us", "volume_by_us", "volume_list_us"))

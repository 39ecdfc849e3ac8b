"""tools/swe_reference.py: the shallow-water model of a config, scored by the report's
rules, with and without the side walls of a flume of given width."""
from __future__ import annotations

import json
import subprocess
import sys


def test_scores_the_config_with_and_without_side_walls(tmp_path, mps):
    out = tmp_path / "swe.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "swe_reference.py"),
                           str(mps.REPO / "configs" / "cadam2d.yaml"), "--n", "0.0125", "--dx", "0.1",
                           "--t-end", "5", "--width", "1.75", "0.2", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["rows"]
    assert [r["width_m"] for r in rows] == [None, 1.75, 0.2]
    p2 = [r["arrival_s"]["P2"] for r in rows]  # 10 m downstream: the narrower, the later
    assert p2[0] <= p2[1] < p2[2], p2
    assert all(r["arrival_s"]["P1_measured"] == rows[0]["arrival_s"]["P1_measured"] for r in rows)
    assert all(0.0 < r["nrms"]["P1"] < 1.0 for r in rows)
    assert "b=0.2" in proc.stdout and "nRMS" in proc.stdout

"""tools/bench_ppe_solvers.py: the PPE system of a real step is solved by every method
to the config's tolerance, and the JSON has one row per method."""
from __future__ import annotations

import json
import subprocess
import sys


def test_every_method_solves_the_kept_system(tmp_path, mps):
    scene = mps.tiny_scene_dict(numerics={"l0": 0.025, "dt": 0.002, "re_laplacian": 2.1, "laplacian": "corrected",
                                          "stages": {"solver": {"type": "pbicgstab", "rtol": 1e-8}}})
    config = mps.write_scene(tmp_path / "tiny.yaml", scene)
    out = tmp_path / "bench.json"
    proc = subprocess.run([sys.executable, str(mps.REPO / "tools" / "bench_ppe_solvers.py"), str(config),
                           "--steps", "3", "--repeat", "1", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["unknowns"] > 200 and data["rtol"] == 1e-8  # the 20 x 20 block less its surface layer
    rows = data["rows"]
    assert rows[0]["method"].startswith("pbicgstab") and len(rows) == 7
    assert all(r["converged"] and r["residual"] <= 1e-7 for r in rows), rows
    # a multigrid preconditioner needs far fewer iterations than Jacobi (its cost per
    # iteration is what the benchmark is for)
    assert all(r["iterations"] < rows[0]["iterations"] for r in rows[1:]), rows
    # the V-cycle on float32 copies of the values is the same preconditioner to about 1e-7
    by_method = {r["method"]: r for r in rows}
    f64, f32 = by_method["pbicgstab_multigrid, 2 sweep(s)"], by_method["pbicgstab_multigrid, 2 sweep(s), float32 V-cycle"]
    assert abs(f32["iterations"] - f64["iterations"]) <= 1, (f64, f32)

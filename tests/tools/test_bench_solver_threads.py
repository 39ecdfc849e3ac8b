"""tools/bench_solver_threads.py: the numba solvers timed on one thread and on all, by
lattice size; with one numba thread there is nothing to compare and it says so."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest


def _bench(mps, tmp_path, threads: str):
    out = tmp_path / "threads.json"
    argv = [sys.executable, str(mps.REPO / "tools" / "bench_solver_threads.py"), "--largest", "2000", "--repeat", "1",
            "--out", str(out)]
    env = dict(os.environ, NUMBA_NUM_THREADS=threads)
    return subprocess.run(argv, capture_output=True, text=True, timeout=600, cwd=tmp_path, env=env), out


def test_the_small_lattices_are_timed_on_one_thread_and_on_two(tmp_path, mps):
    proc, out = _bench(mps, tmp_path, "2")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["results"]
    # 40 x 40 and 12 x 12 x 12, each by both solvers
    assert [(r["rows"], r["solver"]) for r in rows] == [(1600, "pcg"), (1600, "pbicgstab"), (1728, "pcg"),
                                                         (1728, "pbicgstab")]
    assert [r["nnz"] for r in rows] == [20004, 20004, 47944, 47944]  # 13 and 33 entries a row, fewer at the edges
    for r in rows:
        assert r["threads"] == 2 and r["iterations"] > 0
        assert r["ratio_all_to_one"] == pytest.approx(r["all_threads_us_per_iteration"] / r["one_thread_us_per_iteration"])


def test_one_thread_has_nothing_to_compare(tmp_path, mps):
    proc, out = _bench(mps, tmp_path, "1")
    assert proc.returncode == 2 and "nothing to compare" in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()

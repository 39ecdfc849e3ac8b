"""A kernel loaded from numba's cache as the first of its process works when it calls a
parallel kernel without being one (core/__init__.py starts numba's threading layer;
numba/numba#4807).  Before that, the third process below stopped with "LLVM ERROR:
Symbol not found: allocate_sched" or a segmentation fault."""
from __future__ import annotations

import os
import subprocess
import sys

SETUP = "import numpy as np; from mpsframe.core import neighbours; x = np.random.default_rng(1).random((60, 2)); "
# build_skinned_rows has parallel=True; build_neighbour_list, which calls it, has not
CALLEE = SETUP + "print(int(neighbours.build_skinned_rows(x, 0.3, 0.0, np.ones(60, np.bool_), np.zeros(60), 0.3)[0][-1]))"
CALLER = SETUP + "print(int(neighbours.build_neighbour_list(x, 0.3)[0][-1]))"


def test_a_cached_caller_of_a_parallel_kernel_runs_first_in_a_fresh_process(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba_cache")}
    # the parallel kernel is compiled and saved; then the caller, with that kernel loaded
    # from the cache; then the caller is loaded, the first kernel of its process
    runs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
            for code in (CALLEE, CALLER, CALLER)]
    for r in runs:
        assert r.returncode == 0, r.stderr[-2000:]
    pairs = {r.stdout.strip() for r in runs}
    assert len(pairs) == 1 and int(pairs.pop()) > 0  # the same pairs each time

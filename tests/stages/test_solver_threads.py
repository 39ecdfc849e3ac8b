"""A small PPE is solved on one numba thread (numba_kernels.solve_threads): on a 2-core
machine waking the second thread for each parallel loop made a 1,600-row solve 5-6x
slower (tools/bench_solver_threads.py).  Run in a child process with two numba threads,
since the test workers have one each (tests/conftest.py)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from mpsframe.assembly.resolve import resolve_file
from mpsframe.config.loader import ConfigError
from mpsframe.stages.solver.numba_kernels import PARALLEL_NONZEROS

CHILD = r"""
import json, sys
import numba, numpy as np, scipy.sparse as sp
from mpsframe.stages.solver import numba_bicgstab_multigrid as mg, numba_kernels as nk

seen = []
def kernel(indptr, indices, data, diag, b, x0, rtol, maxiter):
    seen.append(numba.get_num_threads())
    if b.size == 3:
        raise FloatingPointError("a kernel that fails")
    return x0.copy(), 1, True

solve = nk.krylov_solve_function(kernel, nk.NumbaKrylovParams())
big = nk.PARALLEL_NONZEROS
out = {"start": numba.get_num_threads()}
for rows in (10, big):
    eye = sp.identity(rows, format="csr")
    out.setdefault("reported", []).append(solve(eye, np.ones(rows), np.ones(rows)).threads)
always = nk.krylov_solve_function(kernel, nk.NumbaKrylovParams(parallel_nonzeros=0))
out["reported"].append(always(sp.identity(10, format="csr"), np.ones(10), np.ones(10)).threads)
try:
    solve(sp.identity(3, format="csr"), np.ones(3), np.ones(3))
except FloatingPointError:
    out["after_failure"] = numba.get_num_threads()
out["krylov"] = seen

def recording(*args):
    out.setdefault("multigrid", []).append(numba.get_num_threads())
    return np.asarray(args[4]).copy(), 1, True
mg.bicgstab_multigrid = recording
stage = mg.NumbaBiCGSTABMultigrid(mg.MultigridParams())
class Ctx: l0, dim, re_lap = 1.0, 2, 2.1
mg_solve = stage.build(Ctx())
mg_always = mg.NumbaBiCGSTABMultigrid(mg.MultigridParams(parallel_nonzeros=0)).build(Ctx())
for side in (8, 160):  # 64 rows; 25,600 rows of the 5-point stencil, 127,360 non-zeros
    A = (sp.kron(sp.identity(side), sp.diags([-1.0, 4.0, -1.0], [-1, 0, 1], shape=(side, side)))
         + sp.diags([-1.0, -1.0], [-side, side], shape=(side * side, side * side))).tocsr()
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side), indexing="ij"), -1).reshape(-1, 2) * 1.0
    out.setdefault("mg_reported", []).append(mg_solve(A, np.ones(side * side), np.zeros(side * side), grid).threads)
out["mg_reported"].append(mg_always(A, np.ones(side * side), np.zeros(side * side), grid).threads)
out["multigrid_nnz"] = int(A.nnz)
out["end"] = numba.get_num_threads()
print(json.dumps(out))
"""


def _child() -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    r = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_small_system_is_solved_on_one_thread_and_a_large_one_on_all():
    out = _child()
    assert out["start"] == 2
    # 10 non-zeros: one thread; PARALLEL_NONZEROS of them: both; 10 with parallel_nonzeros 0:
    # both; the failing 3-row solve: one
    assert out["krylov"] == [1, 2, 2, 1]
    assert out["reported"] == [1, 2, 2] and out["mg_reported"] == [1, 1, 2]  # SolveResult.threads says so
    assert out["after_failure"] == 2 and out["end"] == 2  # the count is given back, after a failure too
    assert out["multigrid_nnz"] == 127_360 < PARALLEL_NONZEROS
    assert out["multigrid"] == [1, 1, 2]


def test_the_threshold_is_a_validated_solver_parameter(tmp_path, mps):
    """``numerics.stages.solver.parallel_nonzeros`` reaches the stage; a negative one is
    refused, naming the key."""
    scene = mps.tiny_scene_dict(numerics={"stages": {"solver": {"type": "pbicgstab", "parallel_nonzeros": 0}}})
    res = resolve_file(mps.write_scene(tmp_path / "zero.yaml", scene), [])
    assert res.stages["solver"].params.parallel_nonzeros == 0
    default = resolve_file(mps.write_scene(tmp_path / "default.yaml", mps.tiny_scene_dict(
        numerics={"stages": {"solver": {"type": "pcg"}}})), [])
    assert default.stages["solver"].params.parallel_nonzeros == PARALLEL_NONZEROS
    scene["numerics"]["stages"]["solver"]["parallel_nonzeros"] = -1
    with pytest.raises(ConfigError, match="numerics.stages.solver.parallel_nonzeros"):
        resolve_file(mps.write_scene(tmp_path / "negative.yaml", scene), [])


def test_check_says_where_the_ppe_is_solved(tmp_path, mps):
    """`mpsframe check` names numba's thread count and, for a numba solver, whether the
    PPE it estimates keeps to one thread (two numba threads, in a child process)."""
    env = {"NUMBA_NUM_THREADS": "2"}
    small = mps.write_scene(tmp_path / "small.yaml", mps.tiny_scene_dict(numerics={"stages": {"solver": {"type": "pcg"}}}))
    r = mps.run_cli("check", small, env=env)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if x.startswith("threads"))
    assert "2 numba threads" in line and "solved on one thread, below the solver's parallel_nonzeros = 300,000" in line
    r = mps.run_cli("check", small, "--set", "numerics.stages.solver.parallel_nonzeros=100", env=env)
    line = next(x for x in r.stdout.splitlines() if x.startswith("threads"))
    assert "solved on all 2 threads, at or above the solver's parallel_nonzeros = 100" in line
    r = mps.run_cli("check", small, "--set", "numerics.stages.solver={type: cg}", env=env)  # scipy: no such choice
    line = next(x for x in r.stdout.splitlines() if x.startswith("threads"))
    assert line.split() == ["threads", "2", "numba", "threads", "(NUMBA_NUM_THREADS)"]

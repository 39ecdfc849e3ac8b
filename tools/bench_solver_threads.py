"""Solver-thread benchmark: the numba Krylov kernels on one thread against all of numba's
threads, by the size of the system, to place the numba solvers'
``parallel_nonzeros`` (mpsframe/stages/solver/numba_kernels.py: PARALLEL_NONZEROS).

Each system is a PPE-like matrix on a square or cubic lattice: a row couples every
lattice neighbour within 2.1 spacings (13 stored entries a row in 2D, 33 in 3D, the
stable set's Laplacian radius) with the weight re/r - 1, and the diagonal is 2 %
heavier than the row's couplings.  ``pcg_jacobi`` and ``pbicgstab_jacobi`` solve it to
rtol 1e-8 from zero, fastest of ``--repeat`` solves at each thread count, the counts
switched with ``numba.set_num_threads`` in this one process.  Prints microseconds per
iteration and the ratio (above 1: the extra threads cost more than they share), and
writes JSON.

    python tools/bench_solver_threads.py --out docs/figures/bench_solver_threads.json
"""
from __future__ import annotations

import argparse
import itertools
import sys
import time

import numba
import numpy as np
import scipy.sparse as sp

from mpsframe.stages.solver.numba_bicgstab import pbicgstab_jacobi
from mpsframe.stages.solver.numba_cg import pcg_jacobi
from mpsframe.stages.solver.numba_kernels import PARALLEL_NONZEROS
from study_output import finish  # tools/study_output.py (tools run as scripts)

SHAPES = [(40, 40), (70, 70), (100, 100), (130, 130), (160, 160), (200, 200), (260, 260),
          (12, 12, 12), (16, 16, 16), (20, 20, 20), (25, 25, 25), (32, 32, 32), (40, 40, 40)]
RADIUS = 2.1  # lattice spacings


def lattice_matrix(shape: tuple[int, ...]) -> sp.csr_matrix:
    """The PPE-like system of the module docstring on a lattice of ``shape`` sites."""
    index = np.arange(int(np.prod(shape))).reshape(shape)
    rows, cols, vals = [], [], []
    for offset in itertools.product(range(-2, 3), repeat=len(shape)):
        r = float(np.linalg.norm(offset))
        if not 0.0 < r <= RADIUS:
            continue
        src = tuple(slice(max(0, -k), n - max(0, k)) for k, n in zip(offset, shape))
        dst = tuple(slice(max(0, k), n - max(0, -k)) for k, n in zip(offset, shape))
        rows.append(index[src].ravel())
        cols.append(index[dst].ravel())
        vals.append(np.full(index[src].size, -(RADIUS / r - 1.0)))
    couplings = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                              shape=(index.size, index.size))
    diagonal = -1.02 * np.asarray(couplings.sum(axis=1)).ravel() + 0.02
    return (couplings + sp.diags(diagonal)).tocsr()


def fastest_solve(kernel, A: sp.csr_matrix, b: np.ndarray, repeat: int) -> tuple[float, int]:
    args = (A.indptr, A.indices, A.data, A.diagonal(), b, np.zeros_like(b), 1e-8, 5000)
    kernel(*args)  # compiled or loaded from the cache
    best, iterations = float("inf"), 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        _, iterations, _ = kernel(*args)
        best = min(best, time.perf_counter() - t0)
    return best, int(iterations)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--largest", type=int, default=None, help="only the lattices of at most this many rows")
    ap.add_argument("--out", default="bench_solver_threads.json")
    args = ap.parse_args(argv)
    threads = numba.get_num_threads()
    if threads == 1:
        print("bench_solver_threads: error: numba has one thread here (NUMBA_NUM_THREADS=1?), so there is nothing "
              "to compare; run it with NUMBA_NUM_THREADS unset or above 1.", file=sys.stderr)
        return 2
    print(f"{threads} numba threads against 1; PARALLEL_NONZEROS = {PARALLEL_NONZEROS:,}")
    print(f"{'lattice':<14}{'rows':>8}{'nnz':>10}  {'solver':<10}{'iters':>6}"
          f"{'1 thread us/it':>16}{f'{threads} threads us/it':>18}{'ratio':>8}")
    results = []
    for shape in [s for s in SHAPES if args.largest is None or int(np.prod(s)) <= args.largest]:
        A = lattice_matrix(shape)
        b = np.random.default_rng(0).random(A.shape[0])
        for name, kernel in (("pcg", pcg_jacobi), ("pbicgstab", pbicgstab_jacobi)):
            numba.set_num_threads(threads)
            many_s, iterations = fastest_solve(kernel, A, b, args.repeat)
            numba.set_num_threads(1)
            one_s, _ = fastest_solve(kernel, A, b, args.repeat)
            numba.set_num_threads(threads)
            row = {"lattice": list(shape), "rows": A.shape[0], "nnz": int(A.nnz), "solver": name,
                   "iterations": iterations, "one_thread_us_per_iteration": 1e6 * one_s / iterations,
                   "all_threads_us_per_iteration": 1e6 * many_s / iterations, "threads": threads,
                   "ratio_all_to_one": many_s / one_s}
            results.append(row)
            print(f"{'x'.join(map(str, shape)):<14}{row['rows']:>8}{row['nnz']:>10}  {name:<10}{iterations:>6}"
                  f"{row['one_thread_us_per_iteration']:>16.1f}{row['all_threads_us_per_iteration']:>18.1f}"
                  f"{row['ratio_all_to_one']:>8.2f}", flush=True)
    return finish([], args.out, {"parallel_nonzeros": PARALLEL_NONZEROS, "repeat": args.repeat, "results": results})


if __name__ == "__main__":
    raise SystemExit(main())

"""Parallel sparse and vector kernels shared by the numba Krylov solvers (pcg, pbicgstab).

Each parallel loop wakes the worker threads once, which on a PPE of 30k rows costs
about as much as a vector update, so the products return the dot products the
iterations need next from the same pass.  A small system is solved on the calling
thread alone (:func:`solve_threads`), where waking the workers would cost more than
the work they share.
"""
from __future__ import annotations

from contextlib import contextmanager

import numba
import numpy as np
from numba import njit, prange
from pydantic import Field

from mpsframe.stages.base import SolveResult, StageParams
from mpsframe.stages.solver.scipy_krylov import relative_residual


# A system with fewer stored non-zeros than this is solved on one thread.  Measured on
# the 2-core development machine (tools/bench_solver_threads.py), where a parallel loop
# costs about 65 us to wake its sleeping worker (OMP_WAIT_POLICY=PASSIVE, mpsframe/__init__.py)
# and 2 us on one thread: one thread was faster per iteration below about 240k
# non-zeros in 2D (13 per row) and in 3D (30 per row), two threads from about 475k.
PARALLEL_NONZEROS = 300_000


def keeps_to_one_thread(nnz: int, parallel_nonzeros: int, threads: int) -> bool:
    """Whether a solve of ``nnz`` stored non-zeros runs on one of numba's ``threads``
    (:func:`solve_threads`; ``mpsframe check`` says which)."""
    return threads > 1 and nnz < parallel_nonzeros


@contextmanager
def solve_threads(nnz: int, parallel_nonzeros: int):
    """Run the enclosed solve on one numba thread when the matrix has fewer than
    ``parallel_nonzeros`` non-zeros (thread counts are per calling thread in numba, so
    this touches no other thread's loops); the count is restored afterwards."""
    before = numba.get_num_threads()
    if not keeps_to_one_thread(nnz, parallel_nonzeros, before):
        yield before
        return
    numba.set_num_threads(1)
    try:
        yield 1
    finally:
        numba.set_num_threads(before)


class NumbaKrylovParams(StageParams):
    rtol: float = Field(1e-8, gt=0, lt=1, description="relative residual |b - A x| / |b| to reach (1)")
    maxiter: int = Field(2000, gt=0, description="iteration cap")
    parallel_nonzeros: int = Field(
        PARALLEL_NONZEROS, ge=0,
        description="a PPE with fewer stored non-zeros is solved on one thread, where waking the others would cost "
                    "more than they share (0: always on every thread; tools/bench_solver_threads.py)")


@njit(inline="always")
def row_dot(indptr, indices, data, x, i):
    """(A x)_i of a CSR matrix.  Column indices are read as unsigned (they are below the
    row count, < 2**32), which drops numba's negative-index wraparound test from the
    inner loop: 0.79 -> 0.50 ms on one core for Case A's 377k non-zeros (scipy: 0.39)."""
    s = 0.0
    for k in range(np.intp(indptr[i]), np.intp(indptr[i + 1])):
        s += data[k] * x[np.uint32(indices[k])]
    return s


@njit(cache=True, parallel=True)
def matvec(indptr, indices, data, x, out):
    """out = A x."""
    for i in prange(out.shape[0]):
        out[i] = row_dot(indptr, indices, data, x, i)


@njit(cache=True, parallel=True)
def matvec_dot(indptr, indices, data, x, out, w):
    """out = A x; returns w . out."""
    wo = 0.0
    for i in prange(out.shape[0]):
        s = row_dot(indptr, indices, data, x, i)
        out[i] = s
        wo += w[i] * s
    return wo


@njit(cache=True, parallel=True)
def matvec_dots(indptr, indices, data, x, out, w):
    """out = A x; returns (out . w, out . out)."""
    ow = 0.0
    oo = 0.0
    for i in prange(out.shape[0]):
        s = row_dot(indptr, indices, data, x, i)
        out[i] = s
        ow += s * w[i]
        oo += s * s
    return ow, oo


@njit(cache=True, parallel=True)
def dot(a, b):
    s = 0.0
    for i in prange(a.shape[0]):
        s += a[i] * b[i]
    return s


def judged_result(A, x, b, iterations, converged, rtol: float, threads: int | None = None) -> SolveResult:
    """A compiled Krylov kernel's answer as a SolveResult: the recursive residual can
    drift from the true one, so the true |b - A x| / |b| is reported and must be within
    10 rtol for the solve to count as converged.  ``threads``: what it ran on."""
    residual = relative_residual(A, x, b)
    return SolveResult(x, int(iterations), residual, bool(converged) and residual <= 10 * rtol, threads)


def krylov_solve_function(kernel, params: NumbaKrylovParams):
    """The stage's ``solve(A, b, x0) -> SolveResult`` around a compiled
    ``kernel(indptr, indices, data, diag, b, x0, rtol, maxiter) -> (x, iterations, converged)``."""

    def solve(A, b, x0):
        if b.size == 0:
            return SolveResult(b.copy(), 0, 0.0, True)
        A = A.tocsr()
        with solve_threads(A.nnz, params.parallel_nonzeros) as threads:
            x, iterations, converged = kernel(
                A.indptr, A.indices, A.data, A.diagonal(), np.ascontiguousarray(b, dtype=np.float64),
                np.ascontiguousarray(x0, dtype=np.float64), params.rtol, params.maxiter,
            )
        return judged_result(A, x, b, iterations, converged, params.rtol, threads)

    return solve

"""PPE solver benchmark: the numba Jacobi-BiCGSTAB against multigrid preconditioning
on one real pressure system of a scene.

Runs the config for ``--steps`` steps with its own solver, keeps the PPE system
(A, b, the first guess and the unknowns' positions) of the last step, and then solves
that system with each method ``--repeat`` times, to the config's relative tolerance:
``pbicgstab`` (Jacobi), ``pbicgstab_multigrid`` (the cell-aggregation V-cycle compiled
with numba, 1 and 2 sweeps, and 2 sweeps reading float32 copies of the matrix values),
and BiCGSTAB preconditioned by one V-cycle of a pyamg hierarchy (smoothed aggregation
or Ruge-Stuben).  Every hierarchy is built for the
matrix, as a step has to.  Prints setup and solve milliseconds, iterations and the true residual,
and writes JSON.  Single systems, so compare the methods' ratios within one run.

    python tools/bench_ppe_solvers.py configs/cadam2d.yaml --steps 500 --out bench_ppe.json
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pyamg

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.stages.registry import register
from mpsframe.stages.solver.cell_multigrid import build_hierarchy
from mpsframe.stages.solver.numba_bicgstab import NumbaBiCGSTAB, pbicgstab_jacobi, right_preconditioned_bicgstab
from mpsframe.stages.solver.numba_bicgstab_multigrid import MultigridParams
from mpsframe.stages.solver.scipy_krylov import relative_residual
from study_output import finish  # tools/study_output.py (tools run as scripts)

CAPTURED: list = []  # the (A, b, x0, positions) of the latest solve


@register
class CapturingBiCGSTAB(NumbaBiCGSTAB):
    """``pbicgstab`` that keeps a copy of the system it solved (for this benchmark)."""

    name = "bench_capturing_pbicgstab"
    uses_positions = True

    def build(self, ctx):
        solve = super().build(ctx)

        def capturing(A, b, x0, positions):
            CAPTURED[:] = [A.tocsr().copy(), np.array(b, dtype=float), np.array(x0, dtype=float), np.array(positions)]
            return solve(A, b, x0)

        return capturing


HIERARCHIES = {
    "SA (symmetric setup)": lambda A: pyamg.smoothed_aggregation_solver(A, symmetry="symmetric", max_coarse=500),
    "SA (non-symmetric setup)": lambda A: pyamg.smoothed_aggregation_solver(A, symmetry="nonsymmetric", max_coarse=500),
    "Ruge-Stuben": lambda A: pyamg.ruge_stuben_solver(A, max_coarse=500),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", type=Path)
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--steps", type=int, default=20, help="steps run before the system is kept")
    ap.add_argument("--repeat", type=int, default=3, help="solves of each method (the fastest is reported)")
    ap.add_argument("--out", default="bench_ppe_solvers.json")
    args = ap.parse_args(argv)
    rtol = float(resolve_file(args.config, args.overrides).stages["solver"].params.rtol)
    res = resolve_file(args.config, [*args.overrides,
                                     f"numerics.stages.solver={{type: bench_capturing_pbicgstab, rtol: {rtol!r}}}"])
    sim = build_simulation(res)
    for _ in range(args.steps):
        sim.step(sim.choose_dt())
    A, b, x0, positions = CAPTURED
    A.sort_indices()
    rows = []
    solve_ms = []
    for _ in range(args.repeat):  # the first call also loads numba's cache
        t0 = time.perf_counter()
        x, it, ok = pbicgstab_jacobi(A.indptr, A.indices, A.data, A.diagonal(), b, x0, rtol, 5000)
        solve_ms.append(1e3 * (time.perf_counter() - t0))
    rows.append({"method": "pbicgstab (Jacobi, numba)", "setup_ms": 0.0, "solve_ms": min(solve_ms),
                 "iterations": int(it), "residual": relative_residual(A, x, b), "converged": bool(ok)})
    mg = MultigridParams()
    # the last variant's V-cycle reads float32 copies of the matrix values (the Krylov
    # products stay float64): it pays only if the solve is bound by the matrix's bytes
    for sweeps, single in ((1, False), (2, False), (2, True)):
        setup, solve = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            h = build_hierarchy(A.indptr, A.indices, A.data, positions, mg.cell * sim.ctx.l0, mg.max_coarse)
            values = A.data
            if single:
                h, values = h._replace(dv=h.dv.astype(np.float32)), A.data.astype(np.float32)
            t1 = time.perf_counter()
            x, it, ok = right_preconditioned_bicgstab(A.indptr, A.indices, A.data, b, x0, rtol, 500, h.inv_diag, h,
                                                      mg.omega, sweeps, mg.scale, values)
            setup.append(1e3 * (t1 - t0))
            solve.append(1e3 * (time.perf_counter() - t1))
        rows.append({"method": f"pbicgstab_multigrid, {sweeps} sweep(s)" + (", float32 V-cycle" if single else ""),
                     "setup_ms": min(setup), "solve_ms": min(solve), "iterations": int(it),
                     "residual": relative_residual(A, x, b), "converged": bool(ok),
                     "levels": [int(n) for n in np.diff(h.row_off)]})
    for name, make in HIERARCHIES.items():
        setup, solve = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            ml = make(A)
            t1 = time.perf_counter()
            history: list[float] = []
            x = ml.solve(b, x0=x0, tol=rtol, accel="bicgstab", maxiter=500, residuals=history)
            setup.append(1e3 * (t1 - t0))
            solve.append(1e3 * (time.perf_counter() - t1))
        residual = relative_residual(A, x, b)
        rows.append({"method": f"BiCGSTAB + V-cycle of {name}", "setup_ms": min(setup), "solve_ms": min(solve),
                     "iterations": len(history) - 1, "residual": residual, "converged": residual <= 10 * rtol,
                     "levels": [int(level.A.shape[0]) for level in ml.levels]})
    print(f"{args.config} {' '.join(args.overrides)}: the PPE of step {args.steps}, {A.shape[0]} unknowns, "
          f"{A.nnz} non-zeros, rtol {rtol:g}; fastest of {args.repeat}")
    print(f"{'method':<50}{'setup ms':>10}{'solve ms':>10}{'total ms':>10}{'iter':>6}{'residual':>10}")
    base = rows[0]["solve_ms"]
    for r in rows:
        r["total_ms"] = r["setup_ms"] + r["solve_ms"]
        r["total_over_pbicgstab"] = r["total_ms"] / base
        print(f"{r['method']:<50}{r['setup_ms']:10.1f}{r['solve_ms']:10.1f}{r['total_ms']:10.1f}"
              f"{r['iterations']:6d}{r['residual']:10.1e}")
    return finish([args.overrides], args.out, {"config": str(args.config), "steps": args.steps,
                                               "unknowns": int(A.shape[0]), "nonzeros": int(A.nnz),
                                               "rtol": rtol, "rows": rows})


if __name__ == "__main__":
    raise SystemExit(main())

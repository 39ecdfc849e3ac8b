"""Hydrograph benchmark: what reading an inflow's rate and volume costs a step.

An inflow asks its hydrograph for the rate and the volume entered several times a step
(the time step's Courant limit, the piston's travel at both ends of the step, the
entry's rows, the recorded row).  This times ``Inflow.rate_at`` and ``Inflow.volume_by``
(arrays built once, mpsframe/config/models.py) against reading the ``[[t, Q], ...]`` list
anew on every call (the code before the twenty-seventh session's change, kept here as
the reference), for records of 10 to 10,000 points, in one process.

    python tools/bench_hydrograph.py [--points 10 1000 10000] [--calls 2000] [--out bench.json]
"""
from __future__ import annotations

import argparse
import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_output import finish  # noqa: E402

from mpsframe.config.models import Inflow  # noqa: E402


def list_rate(discharge, t):
    ts, qs = zip(*discharge)
    return float(np.interp(t, ts, qs))


def list_volume(discharge, t):
    ts, qs = (np.array(c, float) for c in zip(*discharge))
    knots = np.concatenate(([0.0], ts[(ts > 0.0) & (ts < t)], [t]))
    rates = np.interp(knots, ts, qs)
    return float(np.sum(0.5 * (rates[1:] + rates[:-1]) * np.diff(knots)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, nargs="+", default=[10, 1000, 10000])
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--out", default="bench_hydrograph.json")
    args = ap.parse_args(argv)
    rows = []
    print(f"{'points':>7} | {'rate_at (us)':>12} | {'list (us)':>9} | {'x':>6} | {'volume_by (us)':>14} | "
          f"{'list (us)':>9} | {'x':>6}")
    for n in args.points:
        t = np.linspace(0.0, 3600.0, n)
        record = np.column_stack([t, 0.05 + 0.03 * np.sin(t / 100.0)]).tolist()
        f = Inflow(name="station", direction="+x", at=0.0, min=[0.0], max=[0.2], discharge=record)
        at = 1800.0
        assert abs(f.volume_by(at, 0.2) - list_volume(record, at)) < 1e-9 * max(1.0, list_volume(record, at))
        per = {name: 1e6 * timeit.timeit(call, number=args.calls) / args.calls for name, call in (
            ("rate_at", lambda: f.rate_at(at, 0.2)), ("rate_list", lambda: list_rate(record, at)),
            ("volume_by", lambda: f.volume_by(at, 0.2)), ("volume_list", lambda: list_volume(record, at)))}
        rows.append({"points": n, **{k + "_us": v for k, v in per.items()}})
        print(f"{n:>7} | {per['rate_at']:>12.1f} | {per['rate_list']:>9.1f} | {per['rate_list'] / per['rate_at']:>6.1f} | "
              f"{per['volume_by']:>14.1f} | {per['volume_list']:>9.1f} | {per['volume_list'] / per['volume_by']:>6.1f}")
    return finish([], args.out, {"calls": args.calls, "rows": rows})


if __name__ == "__main__":
    raise SystemExit(main())

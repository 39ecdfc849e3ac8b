"""Arrival times of a 2D scene's gauges from the 1D shallow-water model (the model the
flume's source papers use; mpsframe/report/shallow_water.py), beside the measured ones
and those of particle runs of the same scene.

For each Manning n (default: 0 and the config's own friction n) the channel of the
config is run to ``--t-end`` at each ``--dx``; arrivals use the report's definition
(the config's report.gauge_threshold_m, a rise).  ``--run`` adds the gauges.csv of
finished or stopped runs.  Prints a table and writes JSON.

    python tools/swe_reference.py configs/cadam2d.yaml --run RUN_DIR --out swe.json
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from mpsframe import references
from mpsframe.assembly.resolve import resolve_file
from mpsframe.report.metrics import compare_gauge
from mpsframe.report.shallow_water import profile_from_config, simulate
from study_output import finish  # tools/study_output.py (tools run as scripts)


def run_gauges(run_dir: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    data = np.genfromtxt(run_dir / "gauges.csv", delimiter=",", names=True)
    return data["t_s"], {name: data[name] for name in data.dtype.names if name != "t_s"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", type=Path)
    ap.add_argument("--n", type=float, nargs="+", help="Manning n values (default: 0 and the config's)")
    ap.add_argument("--dx", type=float, nargs="+", default=[0.05, 0.02], help="cell widths, m")
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--run", type=Path, action="append", default=[], help="a run directory of the same scene")
    ap.add_argument("--out", default="swe_reference.json")
    args = ap.parse_args(argv)
    cfg = resolve_file(args.config).config
    friction = cfg.numerics.stages.friction
    n_values = args.n or sorted({0.0, float(getattr(friction, "n", 0.0))})
    g = float(np.linalg.norm(cfg.physics.gravity))
    gauges = cfg.scene.gauges
    rep = cfg.report
    measured = {}
    for gauge in gauges:
        if gauge.reference:
            measured[gauge.name] = references.load_gauge_reference(gauge.reference)

    def arrivals(t, series) -> dict[str, float | None]:
        out = {}
        for gauge in gauges:
            t_m, h_m = measured.get(gauge.name, (None, None))
            m = compare_gauge(gauge.name, t, series[gauge.name], t_m, h_m, threshold=rep.gauge_threshold_m,
                              persist_s=rep.arrival_persist_s, initial_window_s=rep.initial_window_s)
            out[gauge.name] = m.arrival_sim_s
            out[f"{gauge.name}_measured"] = m.arrival_meas_s
        return out

    rows = []
    for n in n_values:
        for dx in args.dx:
            t0 = time.perf_counter()
            t, h = simulate(profile_from_config(cfg, dx), g, n, args.t_end, [gg.position[0] for gg in gauges])
            rows.append({"model": f"SWE n={n:g} dx={dx:g}", "n": n, "dx": dx, "wall_s": time.perf_counter() - t0,
                         "arrival_s": arrivals(t, {gg.name: h[:, k] for k, gg in enumerate(gauges)})})
    for run_dir in args.run:
        t, series = run_gauges(run_dir)
        rows.append({"model": f"run {run_dir.name}", "run": str(run_dir), "arrival_s": arrivals(t, series)})
    names = [gg.name for gg in gauges]
    meas = {name: rows[0]["arrival_s"][f"{name}_measured"] for name in names}
    fmt = lambda v: f"{v:8.2f}" if v is not None else f"{'-':>8}"  # noqa: E731
    print(f"{args.config.name}: arrival (s) at h > {rep.gauge_threshold_m:g} m")
    print(f"{'model':<36}" + "".join(f"{name:>8}" for name in names))
    print(f"{'measured':<36}" + "".join(fmt(meas[name]) for name in names))
    for r in rows:
        print(f"{r['model']:<36}" + "".join(fmt(r["arrival_s"][name]) for name in names))
    return finish([], args.out, {"config": str(args.config), "threshold_m": rep.gauge_threshold_m,
                                 "gravity": g, "measured_arrival_s": meas, "rows": rows})


if __name__ == "__main__":
    raise SystemExit(main())

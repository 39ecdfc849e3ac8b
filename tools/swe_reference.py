"""Arrival times of a scene's gauges from the shallow-water model (the model the flumes'
source papers use; mpsframe/report/shallow_water.py: 1D for a 2D scene, 2D in plan for
a 3D one), beside the measured ones and those of particle runs of the same scene.

For each Manning n (default: 0 and the config's own friction n) the plan of the config
is run to ``--t-end`` at each ``--dx``; arrivals use the report's definition (the
config's report keys: threshold, h(0), a rise where the measured depth rises).
``--variant`` adds a group of ``--set`` overrides (';'-separated) run beside the
config as given; ``--run`` adds the gauges.csv of finished or stopped runs;
``--width`` runs each variant again with the friction on the hydraulic radius of a
flume that wide (the side walls a 2D scene leaves out).  Prints a table (arrivals,
then nRMS) and writes JSON.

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
from mpsframe.report.rundir import open_run_dir
from mpsframe.report.shallow_water import grid_from_scene, simulate
from study_output import bad_variant, finish, variants_from  # tools/study_output.py (tools run as scripts)


def run_gauges(run_dir: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The run's gauge series, from the file its outputs name (gauges.csv by default)."""
    run = open_run_dir(run_dir)
    if run.gauge_t is None:
        raise SystemExit(f"{run_dir}: no gauge series ({'; '.join(run.notes)})")
    return run.gauge_t, run.gauge_h


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", type=Path)
    ap.add_argument("--n", type=float, nargs="+", help="Manning n values (default: 0 and the config's)")
    ap.add_argument("--dx", type=float, nargs="+", default=[0.05, 0.02], help="cell widths, m")
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--variant", action="append", default=[], help="';'-separated overrides of one variant")
    ap.add_argument("--run", type=Path, action="append", default=[], help="a run directory of the same scene")
    ap.add_argument("--width", type=float, nargs="+", default=[],
                    help="flume widths b (m): also run with friction on R = b h / (b + 2 h)")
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
            _, t_m, h_m = references.load_gauge_reference_for_report(
                gauge.reference, drop_leading_zeros=rep.drop_leading_zeros)
            measured[gauge.name] = (t_m, h_m)

    def scores(t, series) -> tuple[dict[str, float | None], dict[str, float | None]]:
        """(arrivals, with each gauge's measured one beside it; nRMS) by the report's rules."""
        arrival, nrms = {}, {}
        for gauge in gauges:
            t_m, h_m = measured.get(gauge.name, (None, None))
            m = compare_gauge(gauge.name, t, series[gauge.name], t_m, h_m, threshold=rep.gauge_threshold_m,
                              persist_s=rep.arrival_persist_s, initial_window_s=rep.initial_window_s)
            arrival[gauge.name] = m.arrival_sim_s
            arrival[f"{gauge.name}_measured"] = m.arrival_meas_s
            nrms[gauge.name] = m.nrms
        return arrival, nrms

    variants = variants_from(args.variant)
    if bad_variant("swe_reference", args.config, variants):
        return 2
    rows = []
    for k_var, overrides in enumerate(variants):
        scene_cfg = resolve_file(args.config, overrides).config
        for n in n_values:
            for dx in args.dx:
                grid = grid_from_scene(scene_cfg.scene, scene_cfg.physics.gravity, dx)
                for width in [None, *args.width]:
                    t0 = time.perf_counter()
                    t, h = simulate(grid, g, n, args.t_end, [gg.position for gg in gauges], width_m=width)
                    label = f"SWE v{k_var} n={n:g} dx={dx:g}" + (f" b={width:g}" if width else "")
                    arrival, nrms = scores(t, {gg.name: h[:, k] for k, gg in enumerate(gauges)})
                    rows.append({"model": label, "variant": k_var, "n": n, "dx": dx, "width_m": width,
                                 "wall_s": time.perf_counter() - t0, "arrival_s": arrival, "nrms": nrms})
                    print(f"done: {rows[-1]['model']}: {rows[-1]['wall_s']:.1f} s", flush=True)
    for run_dir in args.run:
        t, series = run_gauges(run_dir)
        arrival, nrms = scores(t, series)
        rows.append({"model": f"run {run_dir.name}", "run": str(run_dir), "arrival_s": arrival, "nrms": nrms})
    names = [gg.name for gg in gauges]

    def cell(a: dict, name: str) -> str:
        sim, meas = a[name], a[f"{name}_measured"]
        if sim is None:
            return f"{'-':>14}"
        return f"{sim:7.2f} ({sim - meas:+5.2f})" if meas is not None else f"{sim:7.2f}{'':>7}"

    print(f"{args.config.name}: arrival (s) where h first departs {rep.gauge_threshold_m:g} m from the "
          "model's h(0), and its error against the measured arrival by the same rule")
    print(f"{'model':<36}" + "".join(f"{name:>15}" for name in names))
    for r in rows:
        meas = "".join(f"{r['arrival_s'][f'{n}_measured'] or float('nan'):7.2f}" for n in names)
        print(f"{r['model']:<36}" + "".join(f"{cell(r['arrival_s'], n):>15}" for n in names) + f"   measured: {meas}")
    print(f"nRMS of h(t) over the record (RMS difference / measured peak)\n{'model':<36}"
          + "".join(f"{name:>15}" for name in names))
    for r in rows:
        print(f"{r['model']:<36}" + "".join(f"{'-' if r['nrms'][n] is None else format(r['nrms'][n], '.3f'):>15}"
                                            for n in names))
    return finish(variants, args.out, {"config": str(args.config), "threshold_m": rep.gauge_threshold_m,
                                 "gravity": g, "measured_arrival_s": meas, "rows": rows})


if __name__ == "__main__":
    raise SystemExit(main())

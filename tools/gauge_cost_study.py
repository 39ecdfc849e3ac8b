"""Accuracy against cost for a scene with measured gauges or probes: each l0 (or variant)
is run to ``--t-end`` and scored by the report's own metrics, next to the wall time it took.

For each ``--l0`` (and each ``--variant``, a ';'-separated group of ``--set``
overrides) the config is run with ``mpsframe``'s time loop into ``--runs-dir`` (one
run directory per row, kept for ``mpsframe report``), one run at a time.  ``--run``
adds finished or stopped run directories of the same scene without re-running them
(their wall time is the one their summary.json records).  Every row is scored over
0..``--t-end`` by ``mpsframe report``'s definitions (arrival: the config's
``report.gauge_threshold_m``; nRMS: RMS difference over the measured peak), so the
numbers are those the report would print.  Prints a table (arrival error and nRMS per
gauge; for each probe with a measured pressure its rise error, its mean over the
measured one's and its nRMS; particles, steps, wall time, solver iterations per step)
and writes JSON.  The
machine is noisy: compare wall times measured in one study, on a quiet machine.
Ctrl-C stops the run in progress after its current step (as ``mpsframe run`` does),
scores it as a stopped row and runs no more.

    python tools/gauge_cost_study.py configs/cadam2d.yaml --l0 0.05 0.035 --t-end 12 \
        --runs-dir /tmp/cadam_cost --run RUN_DIR_AT_L0_002 --out cadam2d_cost.json
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from mpsframe.assembly import rundir
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation
from mpsframe.assembly.stop import StopRequest, handle_signals
from mpsframe.config import ConfigError
from mpsframe.report.build import make_report
from study_output import bad_variant, finish, variants_from  # tools/study_output.py (tools run as scripts)


def score(run_dir: Path, t_end: float) -> dict:
    """The report's gauge metrics of ``run_dir`` over 0..t_end, with its summary's cost."""
    summary = json.loads((run_dir / rundir.SUMMARY_FILE).read_text())
    solver = summary.get("solver", {})  # empty if the run failed before its simulation was built
    result = make_report(run_dir, run_dir / f"report_0_{t_end:g}s", log=lambda msg: None,
                         overrides=[f"report.metrics_until_s={t_end}"])
    config = resolve_file(run_dir / rundir.CONFIG_FILE).config
    return {
        "run_dir": str(run_dir),
        "l0": config.numerics.l0,
        "status": summary["status"],
        "t_reached": summary["t_reached"],
        "particles": sum(summary["particles"].values()),  # at the start
        "particles_at_end": summary["particles_total"],  # less what left through an open outlet
        "fluid": summary["particles"]["fluid"],
        "steps": summary["steps"],
        "wall_time_s": summary["wall_time_s"],
        "steps_per_s": summary["steps_per_s"],
        "solver_iterations_mean": solver.get("iterations_mean"),
        "relative_residual_max": solver.get("relative_residual_max"),
        "gauges": {m.gauge: {"arrival_error_s": m.arrival_error_s, "arrival_ok": m.arrival_ok,
                             "nrms": m.nrms, "peak_error_m": m.peak_error_m} for m in result.metrics},
        "probes": {m.probe: {"rise_error_s": _finite(m.rise_error), "mean_p_Pa": _finite(m.mean),
                             "measured_mean_p_Pa": _finite(m.measured_mean), "peak_p_Pa": _finite(m.peak),
                             "nrms": _finite(m.nrms)} for m in result.pressure},
    }


def _finite(v):
    """A metric for JSON: None where it is nan (no measured record to score against)."""
    return None if v is None or v != v else float(v)


def _flatten(data, prefix: str = "") -> dict:
    if isinstance(data, dict):
        return {k: v for key, val in data.items() for k, v in _flatten(val, f"{prefix}{key}.").items()}
    if isinstance(data, list) and any(isinstance(v, (dict, list)) for v in data):
        return {k: v for i, val in enumerate(data) for k, v in _flatten(val, f"{prefix}{i}.").items()}
    return {prefix[:-1]: data}


def differences(run_dir: Path, config: Path) -> dict:
    """What an existing run's resolved config sets otherwise than ``config`` at the run's
    l0 (dotted key -> the run's value; None where the run lacks the key): the variant it is.
    The run's length and step cap are left out; the study scores its own span."""
    run = resolve_file(run_dir / rundir.CONFIG_FILE)
    base = resolve_file(config, [f"numerics.l0={run.config.numerics.l0}"])
    mine, theirs = _flatten(run.as_dict()), _flatten(base.as_dict())
    skip = ("run.end_time", "run.max_steps")
    return {k: mine.get(k) for k in sorted(set(mine) | set(theirs))
            if mine.get(k) != theirs.get(k) and not k.startswith(skip)}


def _fmt(v, spec: str) -> str:
    return "—" if v is None else format(v, spec)


def _has_a_measured_site(config: Path, overrides: list[str]) -> bool:
    """Whether the scene has a gauge or probe with a measured reference (True where the
    config does not resolve: the run says why)."""
    try:
        scene = resolve_file(config, overrides).config.scene
    except ConfigError:
        return True
    return any(site.reference for site in [*scene.gauges, *scene.probes])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", type=Path)
    ap.add_argument("--l0", type=float, nargs="*", default=[], help="particle spacings to run, m")
    ap.add_argument("--t-end", type=float, required=True, help="simulated time of each run and of the scores, s")
    ap.add_argument("--variant", action="append", default=[], help="';'-separated overrides of one variant")
    ap.add_argument("--set", action="append", default=[], dest="overrides", help="an override for every run")
    ap.add_argument("--run", type=Path, action="append", default=[], help="an existing run directory to score")
    ap.add_argument("--runs-dir", type=Path, default=Path("gauge_cost_runs"))
    ap.add_argument("--out", default="gauge_cost_study.json")
    args = ap.parse_args(argv)
    if not args.l0 and not args.run:  # it wrote a JSON of no rows
        ap.error("give --l0 (spacings to run) or --run (run directories to score), or both")
    if not args.t_end > 0:
        ap.error(f"--t-end must be a positive time, s (got {args.t_end:g})")
    variants = variants_from(args.variant)
    if args.l0 and bad_variant("gauge_cost_study", args.config, variants,
                               [f"numerics.l0={args.l0[0]}", f"run.end_time={args.t_end}", *args.overrides]):
        return 2
    if not _has_a_measured_site(args.config, args.overrides):  # its rows would hold no score
        ap.error(f"{args.config} has no gauge or probe with a measured reference (scene.gauges.K.reference, "
                 "scene.probes.K.reference), so there is nothing to score against")
    rows = []
    stop = StopRequest()
    with handle_signals(stop):
        for l0 in args.l0:
            for k, variant in enumerate(variants):
                if stop.is_set():
                    break
                overrides = [f"numerics.l0={l0}", f"run.end_time={args.t_end}", *args.overrides, *variant]
                out = args.runs_dir / f"l0_{l0:g}_v{k}"
                if out.exists():
                    raise SystemExit(f"{out} exists; pick another --runs-dir or pass it with --run")
                run_simulation(resolve_file(args.config, overrides), rundir.create_run_dir(out), progress=False,
                               stop=stop)
                rows.append({"variant": k, "variant_overrides": variant, **score(out, args.t_end)})
                print(f"{rows[-1]['status']}: l0 = {l0:g} m, variant {k}: {rows[-1]['wall_time_s']:.0f} s", flush=True)
    for run in args.run:
        rows.append({"variant": None, "differs_from_config": differences(run, args.config), **score(run, args.t_end)})
    names = list(rows[0]["gauges"]) if rows else []
    probes = [n for n, p in rows[0]["probes"].items() if p["nrms"] is not None] if rows else []
    head = ["l0 (m)", "variant", "particles", "steps", "wall (s)", "solver it/step"] + \
        [f"{g} arrival err (s)" for g in names] + [f"{g} nRMS" for g in names] + \
        [f"{p} {what}" for p in probes for what in ("rise err (s)", "mean / measured", "nRMS")]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in sorted(rows, key=lambda r: -r["l0"]):
        g = r["gauges"]
        cells = [f"{r['l0']:g}", "run" if r["variant"] is None else str(r["variant"]), str(r["particles"]),
                 str(r["steps"]), f"{r['wall_time_s']:.0f}", _fmt(r["solver_iterations_mean"], ".1f")]
        cells += [_fmt(g[n]["arrival_error_s"], "+.2f") for n in names]
        cells += [_fmt(g[n]["nrms"], ".3f") for n in names]
        for n in probes:
            p = r["probes"].get(n, {})
            ratio = p["mean_p_Pa"] / p["measured_mean_p_Pa"] if p.get("measured_mean_p_Pa") else None
            cells += [_fmt(p.get("rise_error_s"), "+.3f"), _fmt(ratio, ".2f"), _fmt(p.get("nrms"), ".3f")]
        print("| " + " | ".join(cells) + " |")
    payload = {"config": str(args.config), "t_end": args.t_end, "overrides": args.overrides,
               "cpu_count": os.cpu_count(), "rows": rows}
    return finish(variants, args.out, payload)


if __name__ == "__main__":
    raise SystemExit(main())

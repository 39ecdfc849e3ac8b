"""Startup benchmark: how long ``mpsframe run`` takes before it is really stepping.

Runs ``mpsframe run`` twice in subprocesses on a small config with its own numba cache
directory (NUMBA_CACHE_DIR = a fresh temporary folder): the first run finds the cache
empty ("fresh": everything is compiled), the second finds what the first wrote ("warm").
From each run's summary.json it reports ``startup_s`` (process start -> first step
begins: imports, validation, particle generation, stage builds), ``first_step_s`` (the
first step: numba compilation or cache load), their sum, ``compile_time_s`` (build),
the process wall time, and the peak resident memory (MiB) of the run and of its
compile-ahead helper where one started.  Goal: a warm run under 5 s until its first
step is done.

    python tools/bench_startup.py [--config scene.yaml] [--steps 3] [--out bench.json]
        [--variant "KEY=VALUE; ..." ...] [--rounds R]

Each ``--variant`` is a set of ``--set`` overrides for the runs ("" for the config as it
is), e.g. ``--variant run.compile_ahead=false --variant ""``; ``--rounds R`` takes the
fresh and the warm run of every variant R times, the variants in turn within a round, so
that a slow spell of the machine falls on all of them.

Without --config a 2D tank of 10 x 10 fluid particles (l0 = 0.05 m) is used.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from mpsframe.assembly.compile_ahead import usable_cores
from study_output import bad_variant, variants_from  # tools/study_output.py (tools run as scripts)

GOAL_S = 5.0
TINY = {
    "scene": {
        "name": "bench_tiny", "dimension": 2,
        "domain": {"min": [0.0, 0.0], "max": [0.5, 1.0]},
        "fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.5]}],
        "solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]}],
        "gauges": [{"name": "mid", "position": [0.25]}],
    },
    "numerics": {"l0": 0.05, "dt": 0.002},
    "run": {"end_time": 1.0, "progress": False},
}


def run_once(config: Path, out: Path, cache_dir: Path, steps: int, sets: list[str] = ()) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "mpsframe.cli", "run", str(config), "--out", str(out), "--no-progress",
           "--max-steps", str(steps)]
    for item in sets:
        cmd += ["--set", item]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"mpsframe run failed (exit {r.returncode}):\n{r.stderr}")
    s = json.loads((out / "summary.json").read_text())
    return {
        "startup_s": s["startup_s"], "first_step_s": s["first_step_s"],
        "until_first_step_done_s": (s["startup_s"] or 0.0) + (s["first_step_s"] or 0.0),
        "compile_time_s": s["compile_time_s"], "process_wall_s": wall, "steps": s["steps"],
        "particles": sum(s["particles"].values()),
        "compile_ahead": s["segments"][-1].get("compile_ahead"),
        "peak_memory_mib": s.get("peak_memory_mib"),
        "helper_peak_memory_mib": (s["segments"][-1].get("compile_ahead") or {}).get("peak_memory_mib"),
    }


COLS = ("startup_s", "first_step_s", "until_first_step_done_s", "compile_time_s", "process_wall_s")
MEMORY_COLS = ("peak_memory_mib", "helper_peak_memory_mib")  # the run's and its helper's, MiB resident


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", type=Path, help="scene file (default: a tiny 2D tank)")
    ap.add_argument("--steps", type=int, default=3, help="steps per run (default 3)")
    ap.add_argument("--out", type=Path, help="also write the results as JSON here")
    ap.add_argument("--variant", action="append", default=None,
                    help='\';\'-separated KEY=VALUE overrides of one variant ("" for none); repeatable')
    ap.add_argument("--rounds", type=int, default=1, help="fresh and warm runs of each variant (default 1)")
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    variants = variants_from(args.variant or [""], config_as_given=False)
    by_variant = [[] for _ in variants]
    with tempfile.TemporaryDirectory(prefix="mpsframe-bench-") as tmp:
        tmp = Path(tmp)
        config = args.config
        if config is None:
            config = tmp / "tiny.yaml"
            config.write_text(yaml.safe_dump(TINY, sort_keys=False))
        if bad_variant("bench_startup", config, variants):  # refused before the first run
            return 2
        for k in range(args.rounds):
            for i, sets in enumerate(variants):
                cache = tmp / f"numba_cache_{k}_{i}"  # empty: the fresh run compiles everything
                by_variant[i].append({
                    "fresh": run_once(config, tmp / f"run_{k}_{i}_fresh", cache, args.steps, sets),
                    "warm": run_once(config, tmp / f"run_{k}_{i}_warm", cache, args.steps, sets),
                })
    print(f"{'variant':<32}{'round':>6}{'cache':>7}" + "".join(f"{c:>25}" for c in COLS + MEMORY_COLS))
    for sets, rounds in zip(variants, by_variant):
        for k, results in enumerate(rounds):
            for name, r in results.items():
                print(f"{'; '.join(sets) or '(as configured)':<32}{k + 1:>6}{name:>7}"
                      + "".join(f"{r[c]:>25.2f}" for c in COLS)
                      + "".join(f"{r[c]:>25.0f}" if r[c] is not None else f"{'-':>25}" for c in MEMORY_COLS))
    warm = by_variant[0][0]["warm"]
    verdict = {
        "goal_s": GOAL_S,
        "warm_startup_under_goal": warm["startup_s"] < GOAL_S,
        "warm_until_first_step_done_under_goal": warm["until_first_step_done_s"] < GOAL_S,
    }
    print(f"goal: a warm run under {GOAL_S:g} s before stepping -- startup {warm['startup_s']:.2f} s "
          f"({'met' if verdict['warm_startup_under_goal'] else 'missed'}), until the first step is done "
          f"{warm['until_first_step_done_s']:.2f} s ({'met' if verdict['warm_until_first_step_done_under_goal'] else 'missed'})"
          f" (the first variant's first round)")
    report = {"config": str(args.config or "built-in tiny tank"), "steps": args.steps, "python": sys.version.split()[0],
              "cpu_count": os.cpu_count(), "usable_cores": usable_cores(),
              "rounds": args.rounds, "results": by_variant[0][0],
              "variants": [{"sets": sets, "rounds": rounds} for sets, rounds in zip(variants, by_variant)], **verdict}
    if args.out:
        args.out.write_text(json.dumps(report, indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

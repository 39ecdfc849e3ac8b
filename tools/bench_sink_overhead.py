"""Wall-time overhead of the output sinks on a real run (issue: all sinks < 10 %).

Runs the same config twice in one process-free way (two subprocess runs, same machine,
back to back): once with no outputs but the gauge CSV, once with every recording sink
(mcap, rerun, vtk, and ros2 when rclpy is importable) at the given cloud rate; compares
the stepping wall time (summary.json ``loop_wall_s``) and prints a table plus JSON.

Usage: python tools/bench_sink_overhead.py [--config configs/cadam2d.yaml]
       [--steps 150] [--cloud-every 0.1] [--gauge-every 0.02] [--set k=v ...] [--out F]
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]


def run(config: Path, steps: int, outputs: list, overrides: list[str], workdir: Path, tag: str) -> dict:
    cfg = yaml.safe_load(config.read_text())
    cfg["outputs"] = outputs
    path = workdir / f"{tag}.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    out = workdir / tag
    env = dict(os.environ, CI="true", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.setdefault("ROS_DOMAIN_ID", "91")
    cmd = [sys.executable, "-m", "mpsframe.cli", "run", str(path), "--out", str(out), "--no-progress",
           "--max-steps", str(steps)] + [a for o in overrides for a in ("--set", o)]
    proc = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True)
    if proc.returncode not in (0,):
        raise SystemExit(f"{tag} run failed ({proc.returncode}):\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    return json.loads((out / "summary.json").read_text())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(REPO / "configs" / "cadam2d.yaml"))
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--cloud-every", type=float, default=0.1, help="simulated s between particle clouds")
    ap.add_argument("--gauge-every", type=float, default=0.02, help="simulated s between gauge samples")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--out", default="bench_sink_overhead.json")
    args = ap.parse_args(argv)
    sinks = [
        {"type": "gauges_csv", "every_s": args.gauge_every},
        {"type": "mcap", "every_s": args.gauge_every, "cloud_every_s": args.cloud_every},
        {"type": "rerun", "every_s": args.gauge_every, "cloud_every_s": args.cloud_every},
        {"type": "vtk", "every_s": args.cloud_every},
    ]
    if importlib.util.find_spec("rclpy") is not None and os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") == "rmw_fastrtps_cpp":
        sinks.append({"type": "ros2", "every_s": args.gauge_every, "cloud_every_s": args.cloud_every})
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        base = run(Path(args.config), args.steps, [{"type": "gauges_csv", "every_s": args.gauge_every}], args.overrides, work, "baseline")
        full = run(Path(args.config), args.steps, sinks, args.overrides, work, "all_sinks")
    b, f = base["loop_wall_s"], full["loop_wall_s"]
    result = {
        "config": args.config, "steps": args.steps, "overrides": args.overrides,
        "particles": full["particles"], "cloud_every_s": args.cloud_every, "gauge_every_s": args.gauge_every,
        "baseline_loop_wall_s": b, "all_sinks_loop_wall_s": f, "overhead": (f - b) / b,
        "sinks": full["sinks"], "machine": full.get("machine"),
    }
    print(f"{args.config}: {sum(full['particles'].values())} particles, {args.steps} steps")
    print(f"  stepping wall time, gauge CSV only : {b:8.2f} s")
    print(f"  stepping wall time, all sinks      : {f:8.2f} s   overhead {100 * result['overhead']:+.1f} %")
    print("  sink            frames  dropped  worker write s")
    for name, s in full["sinks"].items():
        print(f"  {name:14s} {s.get('written', 0):7d}  {s.get('dropped', 0):7d}  {s.get('write_time_s', 0):12.3f}")
    Path(args.out).write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

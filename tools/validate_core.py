"""Core validation numbers (issue: hydrostatic tank and Martin & Moyce collapse).

Runs configs/tank2d.yaml for 5 s and configs/collapse2d.yaml to T = 3, with the
default stages or with ``--set`` overrides, and prints a table plus JSON (``--out``):
the largest particle speed per 0.5 s window and the bottom-layer pressure against
rho g (H - l0/2); the surge front Z(T) against the tabulated Martin & Moyce (1952)
front (mpsframe/data/martin_moyce_1952/, n^2 = 2, a = 2.25 in).
Usage: python tools/validate_core.py [--set key=value ...] [--out validate_core.json]
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from mpsframe.assembly.pipeline import StepFailure, build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.references import load_martin_moyce_front

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def hydrostatic(overrides, end=5.0):
    sim = build_simulation(resolve_file(CONFIGS / "tank2d.yaml", overrides + [f"run.end_time={end}"]))
    f = sim.state["type"] == 0
    l0 = sim.ctx.l0
    windows, vmax, pb, t_next = [], 0.0, [], 0.5
    status = "completed"
    t0 = time.perf_counter()
    try:
        while sim.t < end - 1e-12:
            sim.step(sim.choose_dt(t_next))
            f = sim.state["type"] == 0
            vmax = max(vmax, float(np.linalg.norm(sim.state["v"][f], axis=1).max()))
            x = sim.state["x"][f]
            pb.append(float(sim.state["p"][f][x[:, 1] < l0].mean()))
            if sim.t >= t_next - 1e-12:
                windows.append({"t_end": round(sim.t, 6), "vmax": vmax, "p_bottom_over_expected": float(np.mean(pb)) / (1000 * 9.8 * (1.0 - l0 / 2))})
                vmax, pb, t_next = 0.0, [], t_next + 0.5
    except StepFailure as exc:
        status = f"failed at t = {sim.t:.3f} s: {exc}"
    return {"status": status, "windows": windows, "wall_s": time.perf_counter() - t0, "steps": sim.step_index}


def collapse(overrides, a=0.1, g=9.8):
    sim = build_simulation(resolve_file(CONFIGS / "collapse2d.yaml", overrides))
    T_m, Z_m = load_martin_moyce_front()
    rows, status = [], "completed"
    t0 = time.perf_counter()
    try:
        for T, Zm in zip(T_m, Z_m):
            if T > 3.0 + 1e-9:
                break
            t_target = T / np.sqrt(2 * g / a)
            while sim.t < t_target - 1e-12:
                sim.step(sim.choose_dt(t_target))
            x = sim.state["x"][sim.state["type"] == 0]
            Z = float((x[x[:, 1] < 0.25 * a, 0].max() + 0.5 * sim.ctx.l0) / a)
            rows.append({"T": float(T), "Z_sim": Z, "Z_measured": float(Zm), "error": (Z - Zm) / Zm})
    except StepFailure as exc:
        status = f"failed at t = {sim.t:.3f} s: {exc}"
    return {"status": status, "fronts": rows, "wall_s": time.perf_counter() - t0, "steps": sim.step_index}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--out", default="validate_core.json")
    args = ap.parse_args(argv)
    result = {"overrides": args.overrides, "hydrostatic": hydrostatic(args.overrides), "collapse": collapse(args.overrides)}
    h, c = result["hydrostatic"], result["collapse"]
    print(f"hydrostatic tank ({h['status']}, {h['steps']} steps, {h['wall_s']:.1f} s wall)")
    print("  window end [s]   max speed [m/s]   bottom p / rho g (H - l0/2)")
    for w in h["windows"]:
        print(f"  {w['t_end']:14.2f}   {w['vmax']:15.3f}   {w['p_bottom_over_expected']:.3f}")
    print(f"collapse ({c['status']}, {c['steps']} steps, {c['wall_s']:.1f} s wall)")
    print("     T   Z sim   Z measured   error")
    for r in c["fronts"]:
        print(f"  {r['T']:4.2f}  {r['Z_sim']:6.3f}  {r['Z_measured']:11.3f}  {100 * r['error']:+6.1f}%")
    Path(args.out).write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

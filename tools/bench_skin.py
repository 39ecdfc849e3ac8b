"""Skin benchmark: a step's neighbour list with one common skin, the same with the pairs
within their radii picked at r*, and with a skin per particle.

With one common skin of 2 dt (max|v| + g dt) for every pair, once the water runs near
the Courant limit that is up to 0.6 l0 on 2.1 l0, and the list holds twice the pairs of
its radius in 3D.  The pipeline can drop the skin after the collision
(``pipeline.pairs_at_r_star``) where the list holds at least
``PAIR_RATIO_WORTH_DROPPING`` times the pairs of its radius, and it gives each particle
a skin sized by the fastest fluid within reach of it (``pipeline.LOCAL_SKIN_FACTOR``,
core/skin.py).  This tool takes a stopped run's saved state, a flow with speed, and
times ``--steps`` steps from it each way, ``--repeats`` times in turn in one process
(the machine is noisy: compare the ratios).  The results are the same to the bit every
way (tests/assembly/test_reproducible.py).

    python tools/bench_skin.py RUN_DIR --steps 20 --out bench_skin.json
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from mpsframe.assembly import pipeline
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.resume import load_resume_point, restore
from study_output import finish  # tools/study_output.py (tools run as scripts)

# (label, PAIR_RATIO_WORTH_DROPPING, LOCAL_SKIN_FACTOR)
WAYS = (("one common skin", float("inf"), None),
        ("common skin, pairs at r*", pipeline.PAIR_RATIO_WORTH_DROPPING, None),
        ("a skin per particle", pipeline.PAIR_RATIO_WORTH_DROPPING, pipeline.LOCAL_SKIN_FACTOR))


def measure(sim, point, threshold: float, factor: float | None, steps: int) -> dict:
    shipped = pipeline.PAIR_RATIO_WORTH_DROPPING, pipeline.LOCAL_SKIN_FACTOR
    pipeline.PAIR_RATIO_WORTH_DROPPING, pipeline.LOCAL_SKIN_FACTOR = threshold, factor
    rebuilds = sim.skin_rebuilds
    try:
        restore(sim, point)
        sim.step(sim.choose_dt())  # numba's cache, and the lists of a moving flow
        sim.timers.clear()
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.step(sim.choose_dt())
        wall = time.perf_counter() - t0
    finally:
        pipeline.PAIR_RATIO_WORTH_DROPPING, pipeline.LOCAL_SKIN_FACTOR = shipped
    return {"steps_per_s": steps / wall, "wall_s": wall, "radius_l0": sim.nbrs.radius / sim.ctx.l0,
            "skin_rebuilds": sim.skin_rebuilds - rebuilds,
            "pairs_with_skin": int(sim.nbrs.index.shape[0]), "pairs_at_r_star": int(sim.nbrs_at_r_star.index.shape[0]),
            "phase_ms_per_step": {k: 1e3 * v / steps for k, v in sim.timers.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path, help="a stopped or completed run (its final_state.npz)")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default="bench_skin.json")
    args = ap.parse_args(argv)
    point = load_resume_point(args.run_dir)
    sim = build_simulation(resolve_file(args.run_dir / "config.resolved.yaml", []))
    results = []
    for rep in range(args.repeats):
        # reversed every other repeat: a way's place in the sequence moves its time
        # (measured: the PPE solve, which no way changes, ran 10-20 % slower in third place)
        for label, threshold, factor in (WAYS if rep % 2 == 0 else WAYS[::-1]):
            results.append({"way": label, "repeat": rep, **measure(sim, point, threshold, factor, args.steps)})
    print(f"{args.run_dir}: {sim.state.n} particles at t = {point.t:.3f} s, {args.steps} steps each way")
    print(f"{'way':<28}{'repeat':>7}{'steps/s':>9}{'reach/l0':>9}{'pairs':>11}{'at r*':>11}{'rebuilds':>9}")
    for r in results:
        print(f"{r['way']:<28}{r['repeat']:>7}{r['steps_per_s']:9.3f}{r['radius_l0']:9.2f}"
              f"{r['pairs_with_skin']:11d}{r['pairs_at_r_star']:11d}{r['skin_rebuilds']:9d}")
    phases = list(dict.fromkeys(k for r in results for k in r["phase_ms_per_step"]))
    print(f"{'phase (ms/step)':<20}" + "".join(f"{r['way'][:13]:>14}" for r in results))
    for ph in phases:
        print(f"{ph:<20}" + "".join(f"{r['phase_ms_per_step'].get(ph, 0.0):14.1f}" for r in results))
    return finish([], args.out, {"run_dir": str(args.run_dir), "t_s": point.t, "results": results})


if __name__ == "__main__":
    raise SystemExit(main())

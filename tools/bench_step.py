"""Step-cost benchmark: wall time per step and per phase for one scene, in variants.

Builds the scene once per variant (a group of ``--set`` overrides), runs ``--warmup``
steps (numba compilation or cache load) and then ``--steps`` timed steps from the same
initial state, and prints steps/s, particle-steps/s, mean solver iterations and the
milliseconds per step of each phase.  Variants run one after the other in the same
process, so compare their ratios, not absolute times, on a noisy machine.  With
``--rounds R`` every variant is built first and the timed steps are taken in R blocks,
the variants in turn (a block of each, then the next block of each), so that a slow
spell of the machine falls on all of them; the table then adds the range of each
variant's block rate over variant 0's in the same round.

    python tools/bench_step.py configs/bend90.yaml --set numerics.l0=0.04 \
        --variant numerics.stages.solver.type=cg --variant numerics.stages.solver.type=pcg \
        --steps 10 --out bench_step.json

Without ``--variant`` the config runs as given.  A variant's overrides are separated by
``;``, as in the study tools, so a value may hold commas
(``--variant "numerics.stages.ppe_source={type: mixed, gamma: 0.0}"``).  Every variant
is validated before the first one runs; a bad one is named and nothing is written.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from study_output import bad_variant, finish, variants_from  # tools/study_output.py (tools run as scripts)


class Measured:
    """One variant's simulation, warmed up, and the time of its timed steps so far."""

    def __init__(self, config: Path, overrides: list[str], warmup: int):
        self.overrides = overrides
        t0 = time.perf_counter()
        self.sim = build_simulation(resolve_file(config, overrides))
        self.build_s = time.perf_counter() - t0
        for _ in range(warmup):
            self.sim.step(self.sim.choose_dt())
        self.sim.timers.clear()
        self.iterations_before = self.sim.solver_stats.iterations_total
        self.steps, self.wall_s, self.block_rates = 0, 0.0, []

    def take(self, steps: int) -> None:
        sim = self.sim
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.step(sim.choose_dt())
        wall = time.perf_counter() - t0
        self.steps += steps
        self.wall_s += wall
        self.block_rates.append(steps / wall)

    def result(self) -> dict:
        sim, steps, wall = self.sim, self.steps, self.wall_s
        n = sim.state.n
        return {
            "overrides": self.overrides,
            "particles": n,
            "fluid": int((sim.state["type"] == 0).sum()),
            "build_s": self.build_s,
            "steps": steps,
            "wall_s": wall,
            "steps_per_s": steps / wall,
            "particle_steps_per_s": n * steps / wall,
            "solver_iterations_mean": (sim.solver_stats.iterations_total - self.iterations_before) / steps,
            "phase_ms_per_step": {k: 1e3 * v / steps for k, v in sim.timers.items()},
            "block_steps_per_s": self.block_rates,
        }


def measure_all(config: Path, variants: list[list[str]], steps: int, warmup: int, rounds: int) -> list[dict]:
    """Each variant's result; with one round a variant is built, stepped and dropped
    before the next is built."""
    if rounds == 1:
        results = []
        for v in variants:
            m = Measured(config, v, warmup)
            m.take(steps)
            results.append(m.result())
            del m
        return results
    measured = [Measured(config, v, warmup) for v in variants]
    blocks = [steps // rounds + (1 if k < steps % rounds else 0) for k in range(rounds)]
    for block in blocks:
        for m in measured:
            m.take(block)
    return [m.result() for m in measured]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", type=Path)
    ap.add_argument("--set", action="append", default=[], dest="overrides", help="applies to every variant")
    ap.add_argument("--variant", action="append", default=[], help="';'-separated overrides of one variant")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=1, help="take the timed steps in this many blocks, variants in turn")
    ap.add_argument("--out", default="bench_step.json")
    args = ap.parse_args(argv)
    if not 1 <= args.rounds <= args.steps:
        print(f"bench_step: error: --rounds {args.rounds} must be between 1 and --steps ({args.steps}).", file=sys.stderr)
        return 2
    variants = variants_from(args.variant, config_as_given=False)
    if bad_variant("bench_step", args.config, variants, args.overrides):
        return 2
    results = measure_all(args.config, [args.overrides + v for v in variants], args.steps, args.warmup, args.rounds)
    phases = list(dict.fromkeys(k for r in results for k in r["phase_ms_per_step"]))
    base = results[0]["wall_s"]
    print(f"{args.config} {' '.join(args.overrides)}: {results[0]['particles']} particles "
          f"({results[0]['fluid']} fluid), {args.steps} steps after {args.warmup} warm-up")
    header = f"{'phase (ms/step)':<20}" + "".join(f"{('variant ' + str(i)):>14}" for i in range(len(results)))
    print(header)
    for ph in phases:
        print(f"{ph:<20}" + "".join(f"{r['phase_ms_per_step'].get(ph, 0.0):14.1f}" for r in results))
    for key, fmt in (("steps_per_s", "{:14.3f}"), ("particle_steps_per_s", "{:14.3g}"), ("solver_iterations_mean", "{:14.1f}")):
        print(f"{key:<20}" + "".join(fmt.format(r[key]) for r in results))
    print(f"{'wall ratio':<20}" + "".join(f"{r['wall_s'] / base:14.3f}" for r in results))
    if args.rounds > 1:
        first = results[0]["block_steps_per_s"]
        spans = []
        for r in results:
            ratios = [a / b for a, b in zip(r["block_steps_per_s"], first)]
            r["block_rate_over_variant_0"] = ratios
            spans.append(f"{min(ratios):.2f}-{max(ratios):.2f}")
        print(f"{'rate / variant 0':<20}" + "".join(f"{x:>14}" for x in spans) + f"   (range over {args.rounds} rounds)")
    return finish(variants, args.out, {"config": str(args.config), "rounds": args.rounds, "results": results})


if __name__ == "__main__":
    raise SystemExit(main())

"""Step a shipped config in-process and record its gauges, as `mpsframe run` would."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.core.gauges import measure_depths
from mpsframe.references import load_gauge_reference
from mpsframe.report.metrics import compare_gauge

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def arrival_errors(config: str, t_end: float, every: float, *overrides: str) -> dict[str, float | None]:
    """Arrival error (s, simulated minus measured; None where either never arrives) of
    every gauge with a reference, by the report's metrics, over 0 .. ``t_end`` (s) with
    the depth sampled every ``every`` s (the gauges' window of 2 l0)."""
    res = resolve_file(CONFIGS / config, [*overrides, f"run.end_time={t_end}"])
    sim = build_simulation(res)
    gauges = [g for g in res.config.scene.gauges if g.reference]
    plan = np.array([np.atleast_1d(g.position) for g in gauges], dtype=float)
    out = np.zeros(len(gauges))
    ts, hs = [], []

    def sample():
        measure_depths(sim.state["x"], sim.state["type"], plan, 2 * sim.ctx.l0, sim.ctx.l0, out)
        ts.append(sim.t)
        hs.append(out.copy())

    sample()
    while sim.t < t_end - 1e-9:
        t_next = min(ts[-1] + every, t_end)
        while sim.t < t_next - 1e-12:
            sim.step(sim.choose_dt(t_next))
        sample()
    t_sim, h_sim = np.array(ts), np.array(hs)
    errors = {}
    for k, g in enumerate(gauges):
        t_meas, h_meas = load_gauge_reference(g.reference)
        keep = t_meas <= t_end
        m = compare_gauge(g.name, t_sim, h_sim[:, k], t_meas[keep], h_meas[keep], reference=g.reference)
        errors[g.name] = m.arrival_error_s
    return errors


def missed(errors: dict, tolerance_s: float) -> dict:
    """Gauges beyond the tolerance (or never reached), judged as the report's arrival_ok."""
    from mpsframe.report.metrics import arrival_within

    return {name: e for name, e in errors.items() if e is None or not arrival_within(e, tolerance_s)}

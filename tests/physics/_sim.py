"""Helpers to step a configured scene in-process and sample it at fixed times."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def simulation(config: str, *overrides: str):
    return build_simulation(resolve_file(CONFIGS / config, list(overrides)))


def advance_to(sim, t_target: float, each_step=None) -> None:
    """Step until ``t_target`` (s), landing on it exactly; ``each_step(sim)`` after each step."""
    while sim.t < t_target - 1e-12:
        sim.step(sim.choose_dt(t_target))
        if each_step is not None:
            each_step(sim)


def fluid(sim) -> np.ndarray:
    return sim.state["type"] == 0

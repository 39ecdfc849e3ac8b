"""Friction stages: ``none`` assembles no phase (the paper's free-slip walls), ``log_law``
and ``manning`` add one before the explicit prediction; Manning's n is converted by
Strickler's relation for the log law; both roughness parameters at once are refused;
``manning`` refuses a scene whose gravity is not along the last axis."""
from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.stages.registry import REGISTRIES

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "collapse2d.yaml"


def test_builtins_registered():
    assert {"none", "log_law", "manning"} <= set(REGISTRIES["friction"].names())


def test_none_assembles_no_phase_and_log_law_one_before_predict():
    plain = build_simulation(resolve_file(CONFIG, ["numerics.l0=0.02"])).phase_names()
    assert "wall_friction" not in plain
    rough = build_simulation(resolve_file(CONFIG, ["numerics.l0=0.02", "numerics.stages.friction.type=log_law",
                                                   "numerics.stages.friction.manning=0.01"])).phase_names()
    assert rough.index("wall_friction") == rough.index("predict") - 1
    assert [p for p in rough if p != "wall_friction"] == plain


def test_manning_to_sand_roughness():
    P = REGISTRIES["friction"].get("log_law").Params
    assert P(manning=0.0125).sand_roughness() == pytest.approx((26 * 0.0125) ** 6)
    assert P().sand_roughness() == 0.0
    assert P(roughness=1e-3).sand_roughness() == 1e-3
    with pytest.raises(ValidationError, match="either"):
        P(roughness=1e-3, manning=0.01)


def test_manning_adds_a_phase_and_its_depth_field():
    sim = build_simulation(resolve_file(CONFIG, ["numerics.l0=0.02", "numerics.stages.friction.type=manning",
                                                 "numerics.stages.friction.n=0.01"]))
    names = sim.phase_names()
    assert names.index("wall_friction") == names.index("predict") - 1
    assert "column_depth" in sim.state
    sim.step(sim.choose_dt())
    fluid = sim.state["type"] == 0
    assert abs(sim.state["column_depth"][fluid].max() - 0.2) <= 0.02  # the 0.2 m column


def test_manning_needs_downward_gravity_along_the_last_axis(tmp_path):
    from mpsframe.config.loader import ConfigError

    with pytest.raises(ConfigError, match=r"numerics.stages.friction.*gravity along the last axis"):
        resolve_file(CONFIG, ["numerics.stages.friction.type=manning", "numerics.stages.friction.n=0.01",
                              "physics.gravity=[9.8, 0.0]"])

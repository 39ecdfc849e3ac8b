"""Friction stages: ``none`` assembles no phase (the paper's free-slip walls), ``log_law``
adds one before the explicit prediction; Manning's n is converted by Strickler's
relation; both roughness parameters at once are refused."""
from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.stages.registry import REGISTRIES

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "collapse2d.yaml"


def test_builtins_registered():
    assert {"none", "log_law"} <= set(REGISTRIES["friction"].names())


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

"""The ``parameters`` section: named numbers, and values written ``=expression`` computed
from them in floats (numbers, names, + - * / **), before the scene is validated."""
from __future__ import annotations

import pytest

from mpsframe.config.loader import load_config


def _fluid_max(mps, tmp_path, expressions, params, overrides=()):
    data = mps.tiny_scene_dict(parameters=params, scene={"fluid": [{"min": [0.0, 0.0], "max": expressions}]})
    cfg, _, _ = load_config(mps.write_scene(tmp_path / "p.yaml", data), list(overrides))
    return cfg.scene.fluid[0].max


def test_expressions_are_computed_from_the_parameters(mps, tmp_path):
    got = _fluid_max(mps, tmp_path, ["=w / 2 + 2 * gap", "=(-depth) ** 2 * 4"], {"w": 0.4, "gap": 0.05, "depth": 0.25})
    assert got == pytest.approx([0.3, 0.25])


def test_a_parameter_set_on_the_command_line_changes_every_expression(mps, tmp_path):
    got = _fluid_max(mps, tmp_path, ["=w", "=w / 2"], {"w": 0.4}, ["parameters.w=0.5"])
    assert got == pytest.approx([0.5, 0.25])


def test_integer_powers_are_taken_in_floats(mps, tmp_path):
    """10 ** 10 ** 10 in Python's integers ran for ever; in floats it overflows at once."""
    from mpsframe.config import ConfigError

    with pytest.raises(ConfigError, match="too large for a number"):
        _fluid_max(mps, tmp_path, [0.5, "=10 ** 10 ** 10"], {})
    assert _fluid_max(mps, tmp_path, ["=2 ** -1", "=0.5 ** 1"], {}) == [0.5, 0.5]


def test_an_expression_nested_too_deeply_is_one_paragraph():
    from mpsframe.config import ConfigError
    from mpsframe.config.loader import _evaluate

    with pytest.raises(ConfigError, match="nests too deeply to read"):
        _evaluate("-" * 100_000 + "1", {}, "scene.fluid.0.max.1")
    assert _evaluate("-" * 300 + "1", {}, "scene.fluid.0.max.1") == 1.0

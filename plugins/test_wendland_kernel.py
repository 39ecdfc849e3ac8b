"""Properties of the example Wendland kernel plugin: zero at and beyond re, W(0) = 1,
positive and strictly decreasing inside the support, smooth (zero slope) at re."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def weight():
    from mpsframe.registry import load_plugin_file

    module = load_plugin_file(HERE / "wendland_kernel.py")
    return module.wendland_weight


@pytest.mark.parametrize("re", [0.1, 2.1, 4.0])
def test_support_and_shape(weight, re):
    assert weight(re, re) == 0.0
    assert weight(1.5 * re, re) == 0.0
    assert weight(0.0, re) == pytest.approx(1.0)
    r = np.linspace(0.0, re, 201)[:-1]
    w = np.array([weight(x, re) for x in r])
    assert np.all(w > 0)
    assert np.all(np.diff(w) < 0)


def test_zero_slope_at_support(weight):
    re, h = 1.0, 1e-4
    slope = (weight(re, re) - weight(re - h, re)) / h
    assert abs(slope) < 1e-6


def test_registered_as_kernel(weight):
    from mpsframe.stages.registry import REGISTRIES

    reg = REGISTRIES["kernel"]
    assert "wendland" in reg.names()
    assert reg.origin_of("wendland").startswith("plugin file wendland_kernel.py")
    assert reg.get("wendland")().build(None) is weight

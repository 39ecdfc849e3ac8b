"""core/kernels.py: the built-in kernels are known by id, any other goes the indirect way."""
from __future__ import annotations

import pytest

from mpsframe.core.kernels import PLUGIN, kernel_id_of, kernel_weight
from mpsframe.stages.registry import REGISTRIES

BUILT_IN = ("singularity_free", "koshizuka", "quadratic")


def _weight(name):
    return REGISTRIES["kernel"].get(name)().build(None)


def test_every_built_in_kernel_has_its_own_id():
    ids = [kernel_id_of(_weight(name)) for name in BUILT_IN]
    assert PLUGIN not in ids
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize("name", BUILT_IN)
def test_dispatch_by_id_gives_the_stage_weight(name):
    w = _weight(name)
    kid = kernel_id_of(w)
    for r in (0.0, 0.01, 0.05, 0.099, 0.1, 0.2):
        assert kernel_weight.py_func(kid, None, r, 0.1) == w(r, 0.1)


def test_an_unknown_kernel_is_called_indirectly():
    def halved(r, re):
        return 0.5 if r < re else 0.0

    assert kernel_id_of(halved) == PLUGIN
    assert kernel_weight.py_func(PLUGIN, halved, 0.05, 0.1) == 0.5

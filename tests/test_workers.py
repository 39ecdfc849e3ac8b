"""How many pytest-xdist workers ``-n auto`` starts (tests/conftest.py): one per usable
core, at most MAX_WORKERS, and at least one."""
from __future__ import annotations

import os

import pytest


def _hook(config):
    """The hook as pytest holds it (conftest modules share one name in sys.modules)."""
    return next(m for m in config.pluginmanager.get_plugins() if hasattr(m, "pytest_xdist_auto_num_workers")
                and hasattr(m, "MAX_WORKERS")).pytest_xdist_auto_num_workers


@pytest.mark.parametrize("cores, workers", [(1, 1), (2, 2), (3, 3), (4, 4), (16, 4), (128, 4)])
def test_one_worker_per_core_at_most_four(pytestconfig, monkeypatch, cores, workers):
    hook = _hook(pytestconfig)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(cores)), raising=False)
    assert hook(pytestconfig) == workers

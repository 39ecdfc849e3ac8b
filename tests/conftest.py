"""Shared fixtures: tiny scenes built in code, and helpers to run the ``mpsframe`` CLI.

``tiny_scene_dict()`` is a 2D tank 0.5 m wide with a 0.5 m deep fluid block at
l0 = 0.05 m (10 x 10 fluid particles), dt = 0.002 s, end_time = 0.01 s (5 steps).  Tests
check plumbing only, never physics.
"""
from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

# Under pytest-xdist each worker already has a core of its own: numba's threads on top
# (2 per worker on a 2-core machine) make the OpenMP layer spin on the other worker's core:
# four heavy physics files took 1.5x as long, the whole suite 1.1x (docs/performance.md).
# Set before any test module imports numba.
if int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")) > 1:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")

# The suite's many small runs mostly find numba's cache warm; a helper compiling beside
# each of them would only take the other worker's core (assembly/compile_ahead.py).
# tests/assembly/test_compile_ahead.py turns it on where it tests it.
os.environ.setdefault("MPSFRAME_COMPILE_AHEAD", "0")

REPO = Path(__file__).resolve().parents[1]
PLUGINS = REPO / "plugins"

TINY: dict[str, Any] = {
    "scene": {
        "name": "tiny",
        "dimension": 2,
        "domain": {"min": [0.0, 0.0], "max": [0.5, 1.0]},
        "fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.5]}],
        "solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]}],
        "gauges": [{"name": "mid", "position": [0.25]}, {"name": "left", "position": [0.1]}],
    },
    "numerics": {"l0": 0.05, "dt": 0.002},
    "run": {"end_time": 0.01, "gauge_interval": 0.004, "progress": False},
}


def deep_update(base: dict, changes: dict) -> dict:
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            deep_update(base[k], v)
        else:
            base[k] = v
    return base


def tiny_scene_dict(**changes: Any) -> dict:
    """A copy of TINY; keyword arguments are merged section-wise (``run={"end_time": 1}``)."""
    return deep_update(copy.deepcopy(TINY), changes)


def write_scene(path: Path, data: dict | None = None, text: str | None = None) -> Path:
    """Write ``data`` as YAML (or the raw ``text``) to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text if text is not None else yaml.safe_dump(data if data is not None else TINY, sort_keys=False))
    return path


@pytest.fixture
def tiny_scene(tmp_path) -> Path:
    """Path of the tiny tank scene (see module docstring) in tmp_path."""
    return write_scene(tmp_path / "tiny.yaml", tiny_scene_dict())


@pytest.fixture
def scene_factory(tmp_path):
    """``make(name="x", **changes) -> Path``: a variant of the tiny scene in tmp_path."""

    def make(name: str = "scene", **changes: Any) -> Path:
        return write_scene(tmp_path / f"{name}.yaml", tiny_scene_dict(**changes))

    return make


def cli_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    env.update(extra or {})
    return env


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 300, env: dict | None = None) -> subprocess.CompletedProcess:
    """``python -m mpsframe.cli ARGS`` in a subprocess (text output captured)."""
    return subprocess.run([sys.executable, "-m", "mpsframe.cli", *map(str, args)], cwd=cwd, env=cli_env(env),
                          capture_output=True, text=True, timeout=timeout)


def popen_cli(*args: str, cwd: Path | None = None, env: dict | None = None, **popen) -> subprocess.Popen:
    """``python -m mpsframe.cli ARGS`` started (``popen``: more of Popen's keywords)."""
    return subprocess.Popen([sys.executable, "-m", "mpsframe.cli", *map(str, args)], cwd=cwd, env=cli_env(env),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def assert_one_paragraph_error(stderr: str) -> str:
    """The CLI's user-error format: one paragraph starting 'mpsframe: error:', no traceback."""
    text = stderr.strip()
    assert text.startswith("mpsframe: error:"), text
    assert "Traceback" not in text, text
    assert "\n\n" not in text, text
    return " ".join(text.split())


@pytest.fixture(scope="session")
def mps():
    """The helpers of this file as one object (tests import no conftest module):
    ``mps.tiny_scene_dict``, ``mps.write_scene``, ``mps.run_cli``, ``mps.popen_cli``,
    ``mps.assert_one_paragraph_error``, ``mps.REPO``, ``mps.PLUGINS``."""
    import types

    return types.SimpleNamespace(
        tiny_scene_dict=tiny_scene_dict, write_scene=write_scene, run_cli=run_cli, popen_cli=popen_cli,
        assert_one_paragraph_error=assert_one_paragraph_error, deep_update=deep_update, REPO=REPO, PLUGINS=PLUGINS,
    )


MAX_WORKERS = 4  # each worker compiles and runs its own scenes: about 1-3 GiB at peak


def pytest_xdist_auto_num_workers(config) -> int:
    """``-n auto`` (pyproject's addopts): one worker per usable core, at most MAX_WORKERS,
    so that a large machine does not start dozens of workers that each compile numba."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, min(cores, MAX_WORKERS))

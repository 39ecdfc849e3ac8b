"""The neighbour list that Simulation.measure_start builds for the first frame serves the
first step when that step would build the same one (same positions, velocities and dt),
and only then; either way the step ends where a step without measure_start ends."""
from __future__ import annotations

import numpy as np
import pytest

from mpsframe.assembly import pipeline
from mpsframe.assembly.resolve import resolve_file


@pytest.fixture
def builds(monkeypatch):
    """The number of neighbour-list builds, counted as they happen."""
    calls = []
    real = pipeline.build_skinned_rows

    def counting(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(pipeline, "build_skinned_rows", counting)
    return calls


def _sim(tmp_path, mps, name, **changes):
    path = mps.write_scene(tmp_path / f"{name}.yaml", mps.tiny_scene_dict(**changes))
    return pipeline.build_simulation(resolve_file(path, []))


def _after_one_step(sim, dt, measured):
    if measured:
        sim.measure_start()
    sim.step(dt)
    return {k: sim.state[k].copy() for k in ("x", "v", "p", "n", "surface")}


def test_the_first_step_takes_the_start_list(tmp_path, mps, builds):
    plain = _after_one_step(_sim(tmp_path, mps, "plain"), 0.002, measured=False)
    assert len(builds) == 1
    measured = _after_one_step(_sim(tmp_path, mps, "measured"), 0.002, measured=True)
    assert len(builds) == 2  # one build for the first frame and the first step together
    for key, value in plain.items():
        assert np.array_equal(value, measured[key]), key


def test_a_first_step_of_another_dt_builds_its_own(tmp_path, mps, builds):
    # the first output lands at 1.5 ms: the first step is shorter than numerics.dt (2 ms)
    plain = _after_one_step(_sim(tmp_path, mps, "plain"), 0.0015, measured=False)
    measured = _after_one_step(_sim(tmp_path, mps, "measured"), 0.0015, measured=True)
    assert len(builds) == 3  # its skin is a 1.5 ms step's
    for key, value in plain.items():
        assert np.array_equal(value, measured[key]), key


def test_a_state_moved_before_the_first_step_builds_its_own(tmp_path, mps, builds):
    sim = _sim(tmp_path, mps, "moved")
    sim.measure_start()
    fluid = np.flatnonzero(sim.state["type"] == 0)
    sim.state["v"][fluid[-1], 0] = 0.5  # m/s: a particle set moving after the first frame
    sim.step(0.002)
    assert len(builds) == 2
    # the second step builds its own list as every later step does
    sim.step(0.002)
    assert len(builds) == 3

"""Step-size choice (Simulation.choose_dt): landing on an output time never takes a
sliver of a step, nor does an end time just after one, because the mixed source's
(eq. 13) density term turns a short step into a velocity kick of order 1/dt."""
from __future__ import annotations

import numpy as np
import pytest

from mpsframe.assembly import rundir
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation

DT = 0.002  # s, numerics.dt of the scenes below


@pytest.fixture
def tank(tmp_path, mps):
    """The tiny tank at rest (no Courant limit): every chosen step is numerics.dt."""
    return build_simulation(resolve_file(mps.write_scene(tmp_path / "tank.yaml", mps.tiny_scene_dict())))


@pytest.mark.parametrize("remaining_in_steps, expected_in_steps", [
    (3.0, [1.0, 1.0, 1.0]),
    (1.0001, [0.50005, 0.50005]),  # not a full step and a 1e-4 sliver
    (1.5, [0.75, 0.75]),
    (0.3, [0.3]),  # a limit closer than one step is reached in one
])
def test_the_last_stretch_before_a_limit_is_split_evenly(tank, remaining_in_steps, expected_in_steps):
    limit = tank.t + remaining_in_steps * DT
    steps = []
    while tank.t < limit - 1e-15:
        steps.append(tank.choose_dt(limit))
        tank.step(steps[-1])
    assert np.allclose(np.array(steps) / DT, expected_in_steps, rtol=1e-9, atol=1e-12)
    assert tank.t == pytest.approx(limit, abs=1e-15)


@pytest.fixture
def collapse(tmp_path, mps):
    """A 0.2 x 0.4 m column released in a 1 m tank at l0 = 0.02 m, stepped to t = 0.2 s."""
    scene = mps.tiny_scene_dict(
        scene={"domain": {"min": [0.0, 0.0], "max": [1.0, 0.6]},
               "fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.4]}],
               "solids": [{"type": "tank", "min": [0.0, 0.0], "max": [1.0, 0.6]}],
               "gauges": [{"name": "g", "position": [0.5]}]},
        numerics={"l0": 0.02, "dt": DT},
    )
    sim = build_simulation(resolve_file(mps.write_scene(tmp_path / "collapse.yaml", scene)))
    while sim.t < 0.2 - 1e-12:
        sim.step(sim.choose_dt(0.2))
    return sim


def _largest_velocity_change(sim, limit: float) -> float:
    """max |v(limit) - v(now)| over fluid particles (m/s), stepping to ``limit``."""
    v_before = sim.state["v"].copy()
    while sim.t < limit - 1e-15:
        sim.step(sim.choose_dt(limit))
    fluid = sim.state["type"] == 0
    return float(np.linalg.norm(sim.state["v"] - v_before, axis=1)[fluid].max())


def test_landing_on_an_output_time_gives_no_velocity_kick(collapse):
    regular = _largest_velocity_change(collapse, collapse.t + DT)
    # an output time 1e-4 of a step beyond the next step: before the last stretch was split
    # evenly, the 2e-7 s remainder changed a velocity by 1.12 m/s, 14 times the 0.082 m/s
    # of a regular step
    landing = _largest_velocity_change(collapse, collapse.t + DT * (1 + 1e-4))
    assert landing < 3.0 * regular, (landing, regular)


def test_two_schedules_a_sliver_apart_take_no_sliver_step(tmp_path, mps):
    """Gauges every 0.02 s and snapshots every 0.0201 s fall due 1e-4 s (0.05 of a step)
    apart at 0.02 s: the snapshot is written with the gauges instead of after a 1e-4 s
    step, and the run records the step range it took."""
    scene = mps.tiny_scene_dict(run={"end_time": 0.05, "gauge_interval": 0.02},
                                outputs=[{"type": "snapshots_npz", "every_s": 0.0201}])
    res = resolve_file(mps.write_scene(tmp_path / "two.yaml", scene))
    steps: list[float] = []
    summary = run_simulation(res, rundir.create_run_dir(tmp_path / "run"), progress=False,
                             on_step=lambda sim: steps.append(sim.dt))
    assert summary["status"] == "completed"
    assert min(steps) >= 0.5 * DT - 1e-12, steps
    assert summary["dt_s"]["min"] == pytest.approx(min(steps))
    assert summary["dt_s"]["max"] == pytest.approx(DT)
    assert summary["segments"][-1]["dt_min_s"] == pytest.approx(min(steps))
    snaps = sorted((tmp_path / "run").rglob("*.npz"))
    assert len(snaps) >= 3  # t = 0, ~0.0201, ~0.0402 (and the last frame)


def test_an_end_time_a_sliver_after_an_output_takes_no_sliver_step(tmp_path, mps):
    """end_time 0.0401 s with gauges every 0.02 s: landing on 0.04 s would leave a 1e-4 s
    step to the end.  The run lands on the end instead and writes the 0.04 s row there."""
    scene = mps.tiny_scene_dict(run={"end_time": 0.0401, "gauge_interval": 0.02})
    res = resolve_file(mps.write_scene(tmp_path / "end.yaml", scene))
    steps: list[float] = []
    summary = run_simulation(res, rundir.create_run_dir(tmp_path / "run"), progress=False,
                             on_step=lambda sim: steps.append(sim.dt))
    assert summary["status"] == "completed" and summary["t_reached"] == pytest.approx(0.0401, abs=1e-12)
    assert min(steps) >= 0.5 * DT - 1e-12, steps
    rows = (tmp_path / "run" / "gauges.csv").read_text().splitlines()[1:]
    times = [float(r.split(",")[0]) for r in rows]
    assert times[:2] == pytest.approx([0.0, 0.02], abs=1e-12)
    assert times[-1] == pytest.approx(0.0401, abs=1e-12) and len(times) == 3


def test_a_step_too_long_to_resolve_a_fall_from_rest_is_named_as_the_cause(tmp_path, capsys, mps):
    """numerics.dt = 1 s (for 1 ms): the first step from rest drops the water out of the
    tank, and the failure said only that particles left the domain; it now says that the
    step lets a particle fall more than half of l0 and to shorten numerics.dt."""
    from mpsframe import cli

    scene = mps.write_scene(tmp_path / "long.yaml", mps.tiny_scene_dict(numerics={"dt": 1.0}, run={"end_time": 2.0, "gauge_interval": 1.0}))
    assert cli.main(["run", str(scene), "--out", str(tmp_path / "run"), "--no-progress"]) == 3
    err = " ".join(capsys.readouterr().err.split())
    assert "left the domain" in err and "this step of dt = 1 s lets a particle fall g dt^2/2 = 4.9 m" in err, err
    assert "give a smaller numerics.dt" in err and "remove_outside" not in err  # not the way on here
    scene = mps.write_scene(tmp_path / "short.yaml", mps.tiny_scene_dict())  # the tiny tank's own 2 ms: no hint
    assert cli.main(["run", str(scene), "--out", str(tmp_path / "run2"), "--no-progress"]) == 0


def test_the_viscous_limit_cuts_dt_and_check_says_so(tmp_path, mps):
    """physics.nu = 1e3 m^2/s (honey's 1e-3 typed without its exponent sign, say): the
    step is cut to 0.2 l0^2 / nu, and check, which printed dt alone, names the cut and
    the step count it makes."""
    from mpsframe.assembly.inspect import check_report

    res = resolve_file(mps.write_scene(tmp_path / "thick.yaml", mps.tiny_scene_dict(physics={"nu": 1e3})))
    sim = build_simulation(res)
    l0 = res.config.numerics.l0
    assert sim.choose_dt() == pytest.approx(0.2 * l0**2 / 1e3, rel=1e-12)
    report = " ".join(check_report(res, sim).split())
    steps = (res.config.run.end_time - res.config.run.start_time) / (0.2 * l0**2 / 1e3)
    assert f"the viscous limit 0.2 l0^2 / nu = {0.2 * l0**2 / 1e3:.3g} s" in report
    assert f"at least {steps:.3g} steps" in report
    water = resolve_file(mps.write_scene(tmp_path / "water.yaml", mps.tiny_scene_dict()))
    assert "viscous limit" not in check_report(water, build_simulation(water))
    assert build_simulation(water).choose_dt() == DT


def test_an_output_interval_under_dt_is_named_with_the_steps_it_costs(tmp_path, mps, capsys):
    """run.gauge_interval = 1e-4 s beside dt = 2 ms: the run lands on every gauge time, so
    every step is 0.1 ms, 20 times the steps, and neither check nor run said why."""
    from mpsframe import cli
    from mpsframe.assembly.inspect import landing_lines

    scene = mps.write_scene(tmp_path / "fine.yaml", mps.tiny_scene_dict(
        run={"end_time": 0.01, "gauge_interval": 1e-4},
        outputs=[{"type": "snapshots_npz", "every_s": 0.001}, {"type": "snapshots_npz", "every_s": 0.004,
                                                               "directory": "slow"}]))
    res = resolve_file(scene)
    lines = landing_lines(res)
    assert len(lines) == 2  # the gauges (1e-4 s) and outputs.0 (1 ms); outputs.1's 4 ms is above dt
    assert lines[0].startswith("landing    the gauges_csv output the run adds for scene.gauges (run.gauge_interval) "
                               "every 0.0001 s is shorter than numerics.dt = 0.002 s")
    assert "about 100 steps where 5 would do" in lines[0]
    assert lines[1].startswith("landing    outputs.0 ('snapshots_npz') every 0.001 s")
    sim = build_simulation(res)
    assert sim.choose_dt(limit=1e-4) == pytest.approx(1e-4)  # what the lines warn of
    assert cli.main(["run", str(scene), "--out", str(tmp_path / "run"), "--no-progress", "--max-steps", "2"]) == 0
    err = " ".join(capsys.readouterr().err.split())
    assert "note: the gauges_csv output the run adds for scene.gauges (run.gauge_interval) every 0.0001 s" in err
    assert landing_lines(resolve_file(mps.write_scene(tmp_path / "plain.yaml", mps.tiny_scene_dict()))) == []

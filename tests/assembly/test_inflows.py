"""The inflow phase (mpsframe/assembly/inflows.py): the buffer stays whole lattice layers,
the fluid that enters is the volume of the hydrograph to one layer, the time step keeps
the Courant limit of the water leaving the face, a step too long for the buffer stops
the run naming the inflow, a stopped run resumes to the uninterrupted run's state, a
face along -x (2D) or +-y (3D) feeds its own side, an entry at the critical depth lets
in only the rows that depth fills, or as many as a pool downstream stands deep, two inflows keep their own
buffers and volumes (as the frame field ``inflows`` and ``inflows.csv`` record them), and
water that runs back over the buffer is named in the summary."""
from __future__ import annotations

import numpy as np
import pytest

import inflow_scenes
from mpsframe.assembly import rundir
from mpsframe.assembly.inflows import inflow_record
from mpsframe.assembly.pipeline import StepFailure, build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.resume import ResumeError, load_resume_point
from mpsframe.assembly.run import run_simulation

L0 = 0.02
L0_JUNCTION = 0.025  # the l0 of _turned_channel
HYDROGRAPH = [[0.0, 0.0], [0.3, 0.08], [0.6, 0.02]]  # m^2/s: up to 0.8 m/s through the 0.1 m face


def _sim(tmp_path, **kw):
    return build_simulation(resolve_file(inflow_scenes.write(tmp_path / "channel.yaml", inflow_scenes.channel(2, L0, **kw))))


def test_the_buffer_feeds_the_hydrographs_volume_in_whole_layers(tmp_path):
    sim = _sim(tmp_path, velocity=None, discharge=HYDROGRAPH)
    (f,), (b,) = sim.res.config.scene.inflows, sim.particles.inflows
    per_layer, one_layer = b.per_layer, b.per_layer * L0**2
    seen_speeds = []
    while sim.t < 0.8 - 1e-12:
        before = set(np.flatnonzero(sim.state["inflow"] == 1))
        sim.step(sim.choose_dt(0.8))
        st = sim.state
        own = st["inflow"] == 1
        assert own.sum() == b.layers * per_layer
        s = st["x"][own, 0]
        assert len(np.unique(np.round(s / L0, 6))) == b.layers  # whole layers, on one lattice
        assert s.max() < 0.0 and s.min() > -b.layers * L0 - 1e-12  # behind the face
        entered = np.array(sorted(before - set(np.flatnonzero(own))))
        if entered.size:  # they leave the buffer as fluid at its speed
            assert (st["type"][entered] == 0).all()
            seen_speeds.append(st["v"][entered, 0].mean())
        fluid = int((st["type"] == 0).sum())
        assert fluid + sim.removed == sim.injected
        assert abs(sim.injected * L0**2 - f.volume_by(sim.t, b.area)) <= one_layer + 1e-12
    assert sim.injected * L0**2 == pytest.approx(f.volume_by(0.8, b.area), abs=one_layer)
    assert sim.injected > 70 and max(seen_speeds) > 0.7  # 0.031 m^2 by 0.8 s; the peak speed 0.8 m/s


def test_a_critical_entry_lets_in_only_the_rows_its_critical_depth_fills(tmp_path):
    data = inflow_scenes.channel(2, L0, velocity=None, discharge=HYDROGRAPH, depth=0.2)
    data["scene"]["inflows"][0]["entry"] = "critical"
    sim = build_simulation(resolve_file(inflow_scenes.write(tmp_path / "critical.yaml", data)))
    (f,), (b,) = sim.res.config.scene.inflows, sim.particles.inflows
    assert b.critical and b.row_count == 10 and b.per_layer == 10
    seen_rows = set()
    while sim.t < 0.8 - 1e-12:
        before = set(np.flatnonzero(sim.state["inflow"] == 1))
        standing = b.standing_rows(sim.state["x"][sim.state["type"] == 0])
        sim.step(sim.choose_dt(0.8))
        st = sim.state
        own = st["inflow"] == 1
        assert own.sum() == b.layers * b.per_layer  # whole layers of the whole face, always
        entered = np.array(sorted(before - set(np.flatnonzero(own))), dtype=np.int64)
        if entered.size:
            rows = b.entry_rows(f.rate_at(sim.t, b.area), standing)
            z = st["x"][entered, 1]
            assert z.max() < rows * L0  # only the rows the critical depth fills
            assert entered.size % rows == 0  # a whole number of layers of those rows
            seen_rows.add(rows)
        # to one layer of the (at most 5) rows open, though the rows change while a layer is on its way
        assert abs(sim.entered["inlet"] * L0**2 - f.volume_by(sim.t, b.area)) <= 5 * L0**2 + 1e-12
    assert sim.entered["inlet"] == sim.injected > 70
    # the peak 0.08 m^2/s (0.3 s) has h_c = 0.087 m: 5 rows; 0.02 m^2/s (0.6 s) 0.034 m: 2 rows (the first
    # layer crosses after 0.033 s, when the one row of a dry start has already become two)
    assert min(seen_rows) == 2 and max(seen_rows) == 5
    assert sim.entry_rows == {"inlet": (2, 5)}  # what the summary records


def test_a_critical_entry_into_a_pool_deeper_than_h_c_enters_below_its_surface(tmp_path):
    data = inflow_scenes.pool(L0)  # 5 rows deep; h_c = 0.011 m: one row when dry
    sim = build_simulation(resolve_file(inflow_scenes.write(tmp_path / "pool.yaml", data)))
    (f,), (b,) = sim.res.config.scene.inflows, sim.particles.inflows
    assert b.entry_rows(0.005) == 1 and b.standing_rows(sim.state["x"][sim.state["type"] == 0]) == 5
    assert inflow_record(sim)[0, 2] == pytest.approx(5 * L0)  # the depth it enters through, as recorded
    tops, speeds = set(), []
    while sim.t < 0.6 - 1e-12:
        before = set(np.flatnonzero(sim.state["inflow"] == 1))
        d0 = sim.travel["inlet"]
        dt = sim.choose_dt(0.6)
        sim.step(dt)
        speeds.append((sim.travel["inlet"] - d0) / dt)
        entered = np.array(sorted(before - set(np.flatnonzero(sim.state["inflow"] == 1))), dtype=np.int64)
        if entered.size:
            tops.add(int(np.rint(sim.state["x"][entered, 1].max() / L0 - 0.5)) + 1)  # rows, from the lowest
        assert abs(sim.entered["inlet"] * L0**2 - f.volume_by(sim.t, b.area)) <= b.per_layer * L0**2 + 1e-12
    # the water enters through the pool's 5 rows (6 as it rises), at Q over their area, not through one
    # row at h_c's 0.25 m/s
    assert tops and min(tops) >= 5 and max(tops) <= 6
    assert sim.entry_rows["inlet"] == (min(tops), max(tops))  # what the summary records
    assert max(speeds) == pytest.approx(0.005 / (5 * L0), rel=0.01) and min(speeds) > 0.005 / (6 * L0) * 0.99


def test_the_time_step_counts_the_inflows_speed(tmp_path):
    sim = _sim(tmp_path, velocity=2.0)  # a dry channel: no fluid moves yet
    dt = sim.choose_dt()
    assert dt == pytest.approx(0.3 * L0 / 2.0)  # courant 0.3, not numerics.dt = 0.004 s


def test_a_step_too_long_for_the_buffer_stops_the_run_naming_the_inflow(tmp_path):
    data = inflow_scenes.channel(2, L0, velocity=1.0)
    data["numerics"].update(courant=None, dt=0.05)  # 2.5 l0 a step: three layers cross; the buffer holds 2
    sim = build_simulation(resolve_file(inflow_scenes.write(tmp_path / "long.yaml", data)))
    with pytest.raises(StepFailure, match="inflow 'inlet': a step of 0.05 s carries 3 layers") as err:
        sim.step(0.05)
    assert err.value.phase == "inflows"


@pytest.mark.parametrize("entry", ["face", "critical"])
def test_a_resumed_run_with_an_inflow_ends_where_the_uninterrupted_run_ends(tmp_path, entry):
    data = inflow_scenes.channel(2, L0, velocity=None, discharge=HYDROGRAPH, end_time=0.3)
    data["scene"]["inflows"][0]["entry"] = entry
    scene = inflow_scenes.write(tmp_path / "channel.yaml", data)
    (tmp_path / "whole").mkdir()
    (tmp_path / "split").mkdir()
    whole = run_simulation(resolve_file(scene), tmp_path / "whole", progress=False)
    first = run_simulation(resolve_file(scene), tmp_path / "split", progress=False, max_steps=40)
    assert first["status"] == "stopped" and 0 < first["injected_particles"] < whole["injected_particles"]
    split = tmp_path / "split"
    if entry == "face":  # as a run saved before the per-inflow count: its whole layers give it back
        summary = rundir.read_summary(split)
        del summary["inflow_particles"]
        rundir.write_summary(split, summary)
    second = run_simulation(resolve_file(split / rundir.CONFIG_FILE), split, progress=False,
                            resume=load_resume_point(split))
    assert second["status"] == "completed" and second["steps"] == whole["steps"]
    assert second["injected_particles"] == whole["injected_particles"]
    # 0.012 m^2 by 0.3 s is 30 particles: face, whole layers of 5; critical, to one layer of the 5 rows open then
    assert whole["injected_particles"] == 30 if entry == "face" else abs(whole["injected_particles"] - 30) <= 5
    assert second["inflow_particles"] == whole["inflow_particles"] == {"inlet": whole["injected_particles"]}
    # the buffer's travel was saved at the stop and taken up again
    assert 0.0 < first["inflow_travel_m"]["inlet"] < whole["inflow_travel_m"]["inlet"]
    assert second["inflow_travel_m"]["inlet"] == pytest.approx(whole["inflow_travel_m"]["inlet"], rel=1e-12)
    assert second["inflow_entry_rows"] == whole["inflow_entry_rows"] == ({} if entry == "face" else
                                                                        {"inlet": [2, 5]})
    with np.load(tmp_path / "whole" / rundir.FINAL_STATE_FILE) as a, np.load(split / rundir.FINAL_STATE_FILE) as b:
        for key in ("x", "v", "p", "type", "inflow"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-12, err_msg=key)
    # the inflow record (added on its own) continues across the stop: the same rows, in order
    whole_rows = (tmp_path / "whole" / "inflows.csv").read_text().splitlines()
    assert (split / "inflows.csv").read_text().splitlines() == whole_rows
    assert whole_rows[0] == "t_s,inlet_q_m2ps,inlet_volume_m2,inlet_depth_m" and len(whole_rows) == 1 + 16  # every 0.02 s
    # at 0.3 s the peak 0.08 m^2/s: the whole 0.1 m face, or h_c's 0.087 m in 5 rows of 0.02 m
    assert [float(c) for c in whole_rows[-1].split(",")] == pytest.approx([0.3, 0.08, whole["injected_particles"] * L0**2,
                                                                          0.1])


def _turned_channel(direction: str) -> dict:
    """A short dry channel fed along ``direction`` (-x in 2D; +y or -y in 3D, 0.2 m wide
    across x) through a face 0.1 m deep at 0.5 m/s, its face 1 m from the far end."""
    l0 = L0_JUNCTION
    if direction == "-x":
        return {"scene": {"name": "turned", "dimension": 2,
                          "domain": {"min": [0.0, 0.0], "max": [1.1, 0.6], "remove_outside": True},
                          "solids": [{"type": "box", "min": [-1.0, -1.0], "max": [2.0, 0.0]}],
                          "inflows": [{"name": "in", "direction": "-x", "at": 1.0, "min": [0.0], "max": [0.1],
                                       "velocity": 0.5}]},
                "numerics": {"l0": l0, "dt": 0.004, "courant": 0.3}, "run": {"end_time": 1.0}}
    lo, hi = (-0.1, 1.0) if direction == "+y" else (0.0, 1.1)
    at = 0.0 if direction == "+y" else 1.0
    return {"scene": {"name": "turned", "dimension": 3,
                      "domain": {"min": [0.0, lo, 0.0], "max": [0.2, hi, 0.6], "remove_outside": True},
                      "solids": [{"type": "box", "min": [-1.0, -1.0, -1.0], "max": [1.2, 2.0, 0.0]},
                                 {"type": "box", "min": [-1.0, -1.0, -1.0], "max": [0.0, 2.0, 1.0]},
                                 {"type": "box", "min": [0.2, -1.0, -1.0], "max": [1.2, 2.0, 1.0]}],
                      "inflows": [{"name": "in", "direction": direction, "at": at, "min": [0.0, 0.0],
                                   "max": [0.2, 0.1], "velocity": 0.5}]},
            "numerics": {"l0": l0, "dt": 0.004, "courant": 0.3, "laplacian": "corrected_limited", "re_laplacian": 2.1,
                         "stages": {"gradient": {"type": "corrected", "reference": "min_dynamic"},
                                    "solver": {"type": "pbicgstab"}}},
            "run": {"end_time": 1.0}}


@pytest.mark.parametrize("direction", ["-x", "+y", "-y"])
def test_an_inflow_along_any_axis_feeds_its_side_of_the_face(tmp_path, direction):
    """The same buffer along -x (2D) and along +-y (3D): the volume enters, and the fluid
    stands on the inflow's side of its face and moves the inflow's way."""
    sim = build_simulation(resolve_file(inflow_scenes.write(tmp_path / "turned.yaml", _turned_channel(direction))))
    (f,), (b,) = sim.res.config.scene.inflows, sim.particles.inflows
    while sim.t < 0.4 - 1e-12:
        sim.step(sim.choose_dt(0.4))
    st = sim.state
    fluid = st["type"] == 0
    s = b.sign * st["x"][fluid, b.axis]
    assert sim.injected > 0 and abs(sim.injected * b.l0 ** st.dim - f.volume_by(sim.t, b.area)) <= b.area * b.l0
    assert (s > b.sign * f.at - 0.5 * b.l0).all()  # downstream of the face
    assert (b.sign * st["v"][fluid, b.axis]).mean() > 0.3  # m/s, the inflow's way (it enters at 0.5)


def test_two_inflows_keep_their_own_buffers_and_volumes(tmp_path):
    """A side channel (+y) joining a main one (+x) in 3D: each buffer stays whole layers of
    its own face and each brings its own volume; the fluid count closes on both."""
    data = _turned_channel("+y")
    scene = data["scene"]
    scene["domain"] = {"min": [-0.1, -0.6, 0.0], "max": [1.5, 0.2, 0.6], "remove_outside": True}
    scene["solids"] = [{"type": "box", "min": [-1, -1, -1], "max": [2.5, 1.2, 0.0]},
                       {"type": "box", "min": [-1, 0.2, -1], "max": [2.5, 1.2, 1.0]},
                       {"type": "box", "min": [-1, -1, -1], "max": [0.6, 0.0, 1.0]},
                       {"type": "box", "min": [0.8, -1, -1], "max": [2.5, 0.0, 1.0]}]
    scene["inflows"] = [
        {"name": "main", "direction": "+x", "at": 0.0, "min": [0.0, 0.0], "max": [0.2, 0.1], "velocity": 0.5},
        {"name": "side", "direction": "+y", "at": -0.5, "min": [0.6, 0.0], "max": [0.8, 0.1], "velocity": 0.3}]
    sim = build_simulation(resolve_file(inflow_scenes.write(tmp_path / "junction.yaml", data)))
    main, side = sim.particles.inflows
    assert (main.per_layer, side.per_layer) == (32, 32)  # 8 x 4 lattice points on each 0.2 m x 0.1 m face
    entered = {1: 0, 2: 0}
    while sim.t < 0.5 - 1e-12:
        before = sim.state["inflow"].copy()
        sim.step(sim.choose_dt(0.5))
        now = sim.state["inflow"][: before.size]
        for k in (1, 2):
            entered[k] += int(((before == k) & (now == 0)).sum())
            own = sim.state["inflow"] == k
            assert own.sum() == 2 * 32 and sim.state["type"][own].min() > 0  # two wall layers, always
    volume = lambda f, b: f.volume_by(0.5, b.area)  # noqa: E731
    for k, (f, b) in enumerate(zip(sim.res.config.scene.inflows, (main, side)), start=1):
        assert abs(entered[k] * b.l0**3 - volume(f, b)) <= b.area * b.l0  # to one layer
    assert entered[1] > entered[2] > 0 and sum(entered.values()) == sim.injected
    # the frame field ``inflows``: each face's rate now and its own volume, counted independently here
    record = inflow_record(sim)
    assert record[:, 0] == pytest.approx([0.5 * main.area, 0.3 * side.area], rel=1e-12)
    assert record[:, 1] == pytest.approx([entered[1] * L0_JUNCTION**3, entered[2] * L0_JUNCTION**3], rel=1e-12)
    assert record[:, 2] == pytest.approx([b.row_count * L0_JUNCTION for b in (main, side)])  # the whole faces
    assert int((sim.state["type"] == 0).sum()) + sim.removed == sim.injected


def test_water_that_runs_back_over_the_buffer_is_named(tmp_path):
    """A channel closed 0.5 m below the face fills above the 0.1 m face within about a
    second and a half; the water then runs back over the buffer and out of the domain
    behind it, and the summary and its table say so (measured by 2.5 s: up to 4 particles
    behind the face at once, 35 of the 310 that entered gone out behind it). The open
    channel of the same inflow reports none."""
    from mpsframe.assembly.inspect import summary_table

    closed = inflow_scenes.channel(2, L0, end_time=2.5, sections=())
    closed["scene"]["domain"]["max"][0] = 0.5
    closed["scene"]["solids"].append({"type": "box", "min": [0.5, -1.0], "max": [1.5, 1.0]})
    (tmp_path / "closed").mkdir()
    summary = run_simulation(resolve_file(inflow_scenes.write(tmp_path / "closed.yaml", closed)), tmp_path / "closed",
                             progress=False)
    assert summary["inflow_backflow"]["inlet"] > 0 and summary["removed_particles"] > 0  # it left behind the face
    assert "fluid particles stood more than l0 behind the face of inflow 'inlet'" in " ".join(summary_table(summary).split())
    (tmp_path / "open").mkdir()
    opened = run_simulation(resolve_file(inflow_scenes.write(tmp_path / "open.yaml", inflow_scenes.channel(2, L0, end_time=1.6))),
                            tmp_path / "open", progress=False)
    assert opened["inflow_backflow"] == {"inlet": 0} and "behind the face" not in summary_table(opened)


def test_a_resumed_run_keeps_the_inflows_rate(tmp_path):
    """The buffer's travel is the rate's integral from t = 0: continued at another speed it
    jumped by the difference, and the step failed ("carries 2 layers"), leaving the run
    marked failed.  The change is refused before the build instead."""
    scene = inflow_scenes.write(tmp_path / "channel.yaml", inflow_scenes.channel(2, L0, velocity=0.5, end_time=0.1))
    split = tmp_path / "split"
    split.mkdir()
    assert run_simulation(resolve_file(scene), split, progress=False)["status"] == "completed"
    for changes, said in ((["scene.inflows.0.velocity=1.0"],
                           "'inlet' fed 0.5 m/s at t = 0 s in the stopped run, in this one 1"),
                          (["scene.inflows.0.velocity=null", "scene.inflows.0.discharge=0.05"],
                           "one by velocity and the other by discharge")):
        with pytest.raises(ResumeError, match=r"--set scene\.inflows\.0\.velocity=\S+ changes the rate of "
                                              r"scene\.inflows\.0 before the stopped run's time t = 0\.1 s") as err:
            run_simulation(resolve_file(split / rundir.CONFIG_FILE, [*changes, "run.end_time=0.2"]), split,
                           progress=False, resume=load_resume_point(split, tuple(changes)))
        assert said in str(err.value)
    assert rundir.read_summary(split)["status"] == "completed"


@pytest.mark.parametrize("entry", ["face", "critical"])
def test_a_resumed_run_takes_a_hydrograph_changed_after_its_time(tmp_path, entry):
    """A flood continued with a new forecast: the hydrograph may change past the stopped
    run's time, and the run then ends where a run fed the new one from the start ends;
    a change before that time is refused, naming the time."""
    held = [[0.0, 0.0], [0.3, 0.08], [0.45, 0.08]]  # HYDROGRAPH up to 0.3 s, then held at its peak
    data = inflow_scenes.channel(2, L0, velocity=None, discharge=HYDROGRAPH, end_time=0.45)
    data["scene"]["inflows"][0]["entry"] = entry
    (tmp_path / "whole").mkdir()
    (tmp_path / "split").mkdir()
    whole = run_simulation(resolve_file(inflow_scenes.write(tmp_path / "whole.yaml", data)), tmp_path / "whole",
                           progress=False)
    data["scene"]["inflows"][0]["discharge"] = held
    split = tmp_path / "split"
    first = run_simulation(resolve_file(inflow_scenes.write(tmp_path / "held.yaml", data)), split, progress=False,
                           max_steps=40)
    assert first["status"] == "stopped" and first["t_reached"] < 0.3
    before = "scene.inflows.0.discharge=[[0.0, 0.0], [0.1, 0.01], [0.45, 0.08]]"
    with pytest.raises(ResumeError, match=r"changes the rate of scene\.inflows\.0 before the stopped run's time .*"
                                          r"'inlet' fed 0\.0266667 m\^2/s at t = 0\.1 s in the stopped run, in "
                                          r"this one 0\.01"):
        run_simulation(resolve_file(split / rundir.CONFIG_FILE, [before]), split, progress=False,
                       resume=load_resume_point(split, (before,)))
    after = f"scene.inflows.0.discharge={HYDROGRAPH}"
    moved = "scene.sections.0.position=[0.6]"  # the rate's change allowed does not let a later key through
    with pytest.raises(ResumeError, match=r"--set scene\.sections\.0\.position=\[0\.6\] changes "
                                          r"scene\.sections\.0\.position, which a resumed run keeps"):
        run_simulation(resolve_file(split / rundir.CONFIG_FILE, [after, moved]), split, progress=False,
                       resume=load_resume_point(split, (after, moved)))
    second = run_simulation(resolve_file(split / rundir.CONFIG_FILE, [after]), split, progress=False,
                            resume=load_resume_point(split, (after,)))
    assert second["status"] == "completed" and second["steps"] == whole["steps"]
    # the new hydrograph's 0.02175 m^2 by 0.45 s (its fall to 0.05 m^2/s), to one layer, not the held 0.024
    entered = second["injected_particles"] * L0**2
    assert second["injected_particles"] == whole["injected_particles"]
    assert abs(entered - 0.02175) <= 5 * L0**2 + 1e-12 and entered < 0.024
    with np.load(tmp_path / "whole" / rundir.FINAL_STATE_FILE) as a, np.load(split / rundir.FINAL_STATE_FILE) as b:
        for key in ("x", "v", "p", "type", "inflow"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-12, err_msg=key)

"""scene.inflows: a face, a direction and one rate (a speed, a discharge or a hydrograph);
each wrong combination is refused naming the inflow, and the CLI refuses a face the
lattice cannot fill or one with no room behind it in one paragraph."""
from __future__ import annotations

import re

import numpy as np
import pytest
from pydantic import ValidationError

import inflow_scenes
from mpsframe.config.models import Inflow, Scene

trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2.0 has it as trapz only


def _scene(dim=2, **inflow):
    scene = inflow_scenes.channel(dim, 0.02)["scene"]
    scene["inflows"][0].update(inflow)
    return scene


@pytest.mark.parametrize("dim, change, needle", [
    (2, {"discharge": 0.05}, "needs exactly one of velocity (m/s) or discharge"),
    (2, {"velocity": None}, "needs exactly one of velocity (m/s) or discharge"),
    (2, {"velocity": None, "discharge": [[0, 0.0], [2, 0.1], [1, 0.0]]},
     "times must increase strictly; point 3 is at t = 1 s after t = 2 s"),
    (2, {"velocity": None, "discharge": [[0, 0.0], [2, -0.1]]}, "the discharge at point 2 (t = 2 s) is -0.1, negative"),
    (2, {"velocity": None, "discharge": -0.1}, "discharge -0.1 is negative"),
    (2, {"direction": "+y"}, "direction +y is for a 3D scene"),
    (2, {"at": -0.5}, "inflow 'inlet' at -0.5 lies outside the domain"),
    (2, {"max": [0.7]}, "its face [0.0, 0.7] along z leaves the domain"),
    (2, {"min": [0.0, 0.0], "max": [0.1, 0.1]}, "face needs 1 (z)"),
    (3, {"min": [0.0], "max": [0.1]}, "face needs 2 (y, z)"),
    (2, {"min": [0.1], "max": [0.1]}, "must be below max"),
    (2, {"entry": "critical"}, "entry 'critical' sets the speed from the discharge"),
    (2, {"entry": "lowest"}, "entry"),
])
def test_bad_inflows_are_refused_by_name(dim, change, needle):
    with pytest.raises(ValidationError, match=re.escape(needle)):
        Scene.model_validate(_scene(dim, **change))


def test_a_scene_needs_fluid_or_an_inflow():
    scene = _scene()
    scene["inflows"] = []
    with pytest.raises(ValidationError, match="the scene has no fluid"):
        Scene.model_validate(scene)
    assert Scene.model_validate(_scene()).fluid == []  # an inflow alone is enough


def test_the_volume_entered_is_the_exact_integral_of_the_hydrograph():
    f = Inflow(name="q", direction="+x", at=0.0, min=[0.0], max=[0.1],
               discharge=[[0.5, 0.0], [2.0, 0.06], [3.0, 0.02], [5.0, 0.0]])
    t = np.linspace(0.0, 6.0, 600_001)
    rate = np.interp(t, [0.5, 2.0, 3.0, 5.0], [0.0, 0.06, 0.02, 0.0])
    for end in (0.3, 1.0, 2.5, 4.0, 6.0):
        m = t <= end
        assert f.volume_by(end, 0.1) == pytest.approx(trapezoid(rate[m], t[m]), abs=1e-9)
    assert f.volume_by(6.0, 0.1) == pytest.approx(0.5 * 1.5 * 0.06 + 0.5 * (0.06 + 0.02) + 0.5 * 2.0 * 0.02)
    # a station record read once into arrays: still exact, and a new list is read anew
    t_rec = np.linspace(0.0, 600.0, 5001)
    record = np.column_stack([t_rec, 0.05 + 0.03 * np.sin(t_rec / 20.0)]).tolist()
    long = Inflow(name="r", direction="+x", at=0.0, min=[0.0], max=[0.1], discharge=record)
    fine = np.linspace(0.0, 333.3, 3_333_001)
    assert long.volume_by(333.3, 0.1) == pytest.approx(trapezoid(np.interp(fine, *zip(*record)), fine), rel=1e-9)
    assert long.rate_at(100.0, 0.1) == pytest.approx(0.05 + 0.03 * np.sin(5.0), abs=1e-6)
    other = long.model_copy(update={"discharge": [[0.0, 1.0], [10.0, 3.0]]})
    assert other.rate_at(5.0, 0.1) == 2.0 and other.volume_by(10.0, 0.1) == pytest.approx(20.0)
    g = Inflow(name="u", direction="-x", at=1.0, min=[0.0], max=[0.1], velocity=0.5)
    assert g.rate_at(3.0, 0.1) == pytest.approx(0.05) and g.volume_by(2.0, 0.1) == pytest.approx(0.1)
    assert g.axis == 0 and g.sign == -1.0


@pytest.mark.parametrize("change, needle", [
    ({"scene": {"domain": {"min": [-0.01, 0.0]}}}, "needs at least l0 = 0.02 m there"),
    ({"scene": {"solids": [{"type": "box", "min": [-1.0, -1.0], "max": [3.0, 0.2]}]}}, "holds no lattice point"),
    ({"scene": {"inflows": [{"name": "inlet", "direction": "+x", "at": 0.0, "min": [0.0], "max": [0.1],
                             "discharge": 0.05, "entry": "critical"}]}, "physics": {"gravity": [-9.8, 0.0]}},
     "enters at its critical depth, which needs gravity along the last axis"),
])
def test_the_cli_refuses_a_face_it_cannot_feed(mps, tmp_path, change, needle):
    data = mps.deep_update(inflow_scenes.channel(2, 0.02), change)
    path = inflow_scenes.write(tmp_path / "channel.yaml", data)
    proc = mps.run_cli("check", path)
    assert proc.returncode != 0
    text = mps.assert_one_paragraph_error(proc.stderr)
    assert "scene.inflows.0" in text and needle in " ".join(text.split())


HYDROGRAPH_CSV = """# station 0042, discharge in m^2/s per metre of width
t_s,q_m2ps,flag
0.0,0.0,good
2.0,0.08,good

8.0,0.0,estimated
"""


def test_a_hydrograph_file_beside_the_scene_is_read_into_the_config(mps, tmp_path):
    """``discharge: name.csv`` (relative to the scene file): its t, Q rows, with a header, a
    comment, a blank line and a third column, become the inflow's hydrograph, and the
    resolved config a run writes holds the rows themselves."""
    from mpsframe.assembly.resolve import resolve_file

    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "flood.csv").write_text(HYDROGRAPH_CSV)
    data = inflow_scenes.channel(2, 0.02, velocity=None, discharge="flood.csv")
    res = resolve_file(inflow_scenes.write(tmp_path / "cases" / "channel.yaml", data))
    assert res.config.scene.inflows[0].discharge == [[0.0, 0.0], [2.0, 0.08], [8.0, 0.0]]
    assert "flood.csv" not in res.to_yaml() and "- 0.08" in res.to_yaml()


def test_a_hydrograph_file_named_by_set_is_read_from_the_current_directory(tmp_path, monkeypatch):
    """A file typed on the command line is where the user stands, as --out is; so a
    resumed run, whose scene file is its run directory's config, takes a new forecast
    from where it is typed.  The scene file's own names stay beside it."""
    from mpsframe.assembly.resolve import resolve_file

    (tmp_path / "cases").mkdir()
    (tmp_path / "here").mkdir()
    (tmp_path / "cases" / "flood.csv").write_text(HYDROGRAPH_CSV)
    (tmp_path / "here" / "forecast.csv").write_text("t,q\n0,0\n3,0.05\n")
    scene = inflow_scenes.write(tmp_path / "cases" / "channel.yaml",
                                inflow_scenes.channel(2, 0.02, velocity=None, discharge="flood.csv"))
    monkeypatch.chdir(tmp_path / "here")
    assert resolve_file(scene).config.scene.inflows[0].discharge == [[0.0, 0.0], [2.0, 0.08], [8.0, 0.0]]
    typed = resolve_file(scene, ["scene.inflows.0.discharge=forecast.csv"])
    assert typed.config.scene.inflows[0].discharge == [[0.0, 0.0], [3.0, 0.05]]


@pytest.mark.parametrize("text, needle", [
    (None, "flood.csv does not exist"),
    ("t,q\n0,0\n1,abc\n", "flood.csv, line 3: expected two numbers 't, Q', got '1,abc'"),
    ("t,q\n", "holds no 't, Q' rows"),
    ("0,0\n2,0.1\n1,0\n", "point 3 is at t = 1 s after t = 2 s"),
])
def test_a_bad_hydrograph_file_is_named_with_its_key(mps, tmp_path, text, needle):
    if text is not None:
        (tmp_path / "flood.csv").write_text(text)
    data = inflow_scenes.channel(2, 0.02, velocity=None, discharge="flood.csv")
    proc = mps.run_cli("check", inflow_scenes.write(tmp_path / "channel.yaml", data))
    assert proc.returncode == 2
    message = " ".join(mps.assert_one_paragraph_error(proc.stderr).split())
    assert "scene.inflows.0" in message and needle in message

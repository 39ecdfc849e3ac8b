"""The inflow faces the report rebuilds from a run's config (mpsframe/report/inflow_faces.py):
a velocity inflow whose face is not a whole number of lattice layers deep feeds the
particles through its lattice area, and the prescribed rate and the shallow-water source
of the report take that area, not the face's extent; the source of a critical entry
enters below the water standing in its cells, as the particles do."""
from __future__ import annotations

import pytest

import inflow_scenes
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file
from mpsframe.report.discharge_section import prescribed_inflows
from mpsframe.report.inflow_faces import fed_faces
from mpsframe.report.shallow_water import grid_from_scene


def test_a_velocity_inflow_is_fed_through_the_lattice_area_everywhere(tmp_path):
    data = inflow_scenes.channel(2, 0.02, velocity=0.5, depth=0.11)  # lattice points at 0.01 ... 0.09 m: 5 of them
    res = resolve_file(inflow_scenes.write(tmp_path / "c.yaml", data))
    (built,) = build_simulation(res).particles.inflows
    config = res.as_dict()
    scene, (face,) = fed_faces(config)
    assert face.per_layer == built.per_layer == 5 and face.area == pytest.approx(0.1)  # not the 0.11 m extent
    (_, t, q), = prescribed_inflows(config, end_time=1.0)
    assert q == pytest.approx([0.05] * len(t))  # 0.5 m/s through 0.1 m, as the buffer moves
    gravity = config["physics"]["gravity"]
    fed = grid_from_scene(scene, gravity, 0.02, [face.area_into]).inflows[0]
    assert fed.rate(0.3) == pytest.approx(0.05) and fed.speed(0.3) == pytest.approx(0.5)
    assert grid_from_scene(scene, gravity, 0.02).inflows[0].rate(0.3) == pytest.approx(0.055)  # the extent's


def test_the_shallow_water_source_of_a_critical_entry_enters_below_the_water_standing_there(tmp_path):
    data = inflow_scenes.channel(2, 0.02, velocity=None, discharge=0.005, depth=0.2)
    data["scene"]["inflows"][0]["entry"] = "critical"  # h_c = 0.011 m: one row of 0.02 m when dry
    config = resolve_file(inflow_scenes.write(tmp_path / "c.yaml", data)).as_dict()
    scene, (face,) = fed_faces(config)
    grid = grid_from_scene(scene, config["physics"]["gravity"], 0.02, [face.area_into])
    (src,) = grid.inflows
    h = grid.depth.astype(float).copy()
    assert src.speed(0.3) == pytest.approx(0.25) and src.speed(0.3, h) == pytest.approx(0.25)  # dry
    h[src.cells] = 0.1  # a pool 5 rows deep at the face: Q over 0.1 m
    assert src.speed(0.3, h) == pytest.approx(0.05)
    h[src.cells] = 0.5  # deeper than the face: the whole face
    assert src.speed(0.3, h) == pytest.approx(0.005 / 0.2)

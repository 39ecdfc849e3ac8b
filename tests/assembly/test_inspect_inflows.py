"""``mpsframe check``'s inflow lines (mpsframe/assembly/inspect.py): a critical entry names
the rows its peak's critical depth opens, and the rows a pool standing at its face opens
at the start where that is more."""
from __future__ import annotations

import inflow_scenes
from mpsframe.assembly.inspect import check_report
from mpsframe.assembly.pipeline import build_simulation
from mpsframe.assembly.resolve import resolve_file


def _inflow_line(tmp_path, data):
    res = resolve_file(inflow_scenes.write(tmp_path / "scene.yaml", data))
    (line,) = [ln for ln in check_report(res, build_simulation(res)).splitlines() if ln.startswith("inflow ")]
    return line


def test_check_names_the_rows_a_pool_at_the_face_opens(tmp_path):
    line = _inflow_line(tmp_path, inflow_scenes.pool(0.02))
    assert "up to 1 of the face's 10 rows" in line
    assert "(at the start 5: the water standing at the face)" in line


def test_check_of_a_dry_channel_names_only_the_critical_rows(tmp_path):
    data = inflow_scenes.channel(2, 0.02, velocity=None, discharge=0.005, depth=0.2)
    data["scene"]["inflows"][0]["entry"] = "critical"
    line = _inflow_line(tmp_path, data)
    assert "up to 1 of the face's 10 rows" in line and "at the start" not in line


def test_check_names_the_step_an_inflows_speed_cuts(tmp_path):
    """A discharge typed a million times too large entered at 6.7e9 m/s in flood2d, and
    the run crept at steps of 4.5e-13 s with check showing dt = 2 ms; the channel here at
    1e4 m^2/s through its 0.1 m face: 1e5 m/s, steps of 0.3 x 0.02 / 1e5 = 6e-8 s."""
    data = inflow_scenes.channel(2, 0.02, velocity=None, discharge=1e4)
    res = resolve_file(inflow_scenes.write(tmp_path / "scene.yaml", data))
    text = check_report(res, build_simulation(res))
    assert "inflow inlet enters at up to 1e+05 m/s, at which the Courant limit cuts every step to 6e-08 s" in text
    plain = resolve_file(inflow_scenes.write(tmp_path / "plain.yaml", inflow_scenes.channel(2, 0.02)))
    assert "Courant limit cuts every step" not in check_report(plain, build_simulation(plain))  # 0.5 m/s

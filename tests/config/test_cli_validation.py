"""Every invalid input to ``mpsframe run`` / ``check``: exit code 2, one paragraph on stderr
that names the key (its YAML path) and, where known, its line, no traceback, and no run
directory created.  Most cases run in-process (``cli.main``); two run as subprocesses to
check the real console behaviour."""
from __future__ import annotations

import pytest

from mpsframe import cli

# (id, changes to the tiny scene, text that must appear in the message, line expected?)
BAD_VALUES = [
    ("unknown_key", {"scene": {"bogus": 1}}, "scene.bogus", True),
    ("wrong_type", {"numerics": {"dt": "fast"}}, "numerics.dt", True),
    ("l0_zero", {"numerics": {"l0": 0}}, "numerics.l0", True),
    ("l0_infinite", {"numerics": {"l0": float("inf")}}, "numerics.l0", True),
    ("density_nan", {"physics": {"rho": float("nan")}}, "physics.rho", True),
    ("stage_param_infinite", {"numerics": {"stages": {"solver": {"type": "cg", "rtol": float("inf")}}}},
     "numerics.stages.solver.rtol", True),
    # 2.5e+13 particles: refused before the lattice is generated, which ran out of memory
    ("l0_beyond_memory", {"numerics": {"l0": 1e-7}}, "fills the fluid blocks with about 2.5e+13 particles", True),
    ("re_below_l0", {"numerics": {"re_laplacian": 0.5}}, "numerics.re_laplacian", True),
    ("negative_density", {"physics": {"rho": -1000.0}}, "physics.rho", True),
    ("end_before_start", {"run": {"start_time": 0.5, "end_time": 0.1}}, "end_time", True),
    ("gauge_outside", {"scene": {"gauges": [{"name": "far", "position": [2.0]}]}}, "outside the domain", True),
    ("unknown_stage", {"numerics": {"stages": {"kernel": {"type": "nope"}}}}, "numerics.stages.kernel.type", True),
    ("bad_stage_param", {"numerics": {"stages": {"solver": {"type": "cg", "rtol": -1}}}}, "numerics.stages.solver.rtol", True),
    ("unknown_sink", {"outputs": [{"type": "no_such_sink"}]}, "outputs.0.type", True),
    ("bad_schedule", {"outputs": [{"type": "snapshots_npz", "every_s": -1}]}, "outputs.0.every_s", True),
    ("bad_reference", {"scene": {"gauges": [{"name": "g", "position": [0.2], "reference": "nope:G1"}]}},
     "scene.gauges.0.reference", False),
    ("gate_at_rest", {"scene": {"gates": [{"min": [0.2, 0.0], "max": [0.3, 0.6], "lift_speed": 0.0}]}},
     "scene.gates.0.lift_speed", True),
    ("gate_outside", {"scene": {"gates": [{"min": [0.7, 0.0], "max": [0.8, 0.6], "lift_speed": 1.0}]}},
     "gates[0] [0.7, 0.8] along x lies outside the domain [0.0, 0.5]", True),
    ("gate_3d_in_2d", {"scene": {"gates": [{"min": [0.2, 0.0, 0.0], "max": [0.3, 0.6, 0.1], "lift_speed": 1.0}]}},
     "gates[0].min", True),
    ("missing_plugin", {"plugins": ["no_such_plugin.py"]}, "plugins.0", True),
    ("bad_velocity_reference", {"scene": {"gauges": [{"name": "g", "position": [0.2], "velocity_reference": "nope:G1"}]}},
     "scene.gauges.0.velocity_reference", False),
    ("gauge_sink_without_gauges", {"scene": {"gauges": []}, "outputs": [{"type": "gauges_csv"}]},
     "the output 'gauges_csv' writes gauge series only, and scene.gauges is empty", True),
    ("velocity_sink_without_gauges", {"scene": {"gauges": []}, "outputs": [{"type": "gauge_velocity_csv"}]},
     "the output 'gauge_velocity_csv' writes gauge series only", True),
    ("topic_velocity_without_gauges", {"scene": {"gauges": []},
                                       "outputs": [{"type": "mcap", "gauge_velocity": ["surface"]}]},
     "outputs.0.gauge_velocity (bad.yaml, line", True),
    ("section_outside", {"scene": {"sections": [{"name": "s", "position": [2.0]}]}},
     "section 's' position [2.0] lies outside the domain", True),
    ("section_3d_keys_in_2d", {"scene": {"sections": [{"name": "s", "start": [0.1], "end": [0.2]}]}},
     "section 's' needs position in a 2D scene", True),
    ("discharge_sink_without_sections", {"outputs": [{"type": "discharge_csv"}]},
     "the output 'discharge_csv' writes section series only, and scene.sections is empty", True),
    ("topic_discharge_without_sections", {"outputs": [{"type": "rerun", "discharge": True}]},
     "outputs.0.discharge (bad.yaml, line", True),
    ("inflow_sink_without_inflows", {"outputs": [{"type": "inflow_csv"}]},
     "the output 'inflow_csv' writes inflow series only, and scene.inflows is empty", True),
    ("topic_inflows_without_inflows", {"outputs": [{"type": "mcap", "inflows": True}]},
     "outputs.0.inflows (bad.yaml, line", True),
    ("probe_outside", {"scene": {"probes": [{"name": "p", "position": [2.0, 0.1]}]}},
     "probe 'p' at [2.0, 0.1] lies outside the domain", True),
    ("fluid_beyond_the_domain", {"scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.8, 0.5]}]}},
     "fluid[0] [0.0, 0.8] along x leaves the domain [0.0, 0.5]", True),
    # 0.5 m typed as 0.005 m: no lattice layer at l0 = 0.05 m, a run of walls alone before
    ("fluid_thinner_than_l0", {"scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.005]}]}},
     "scene.fluid (bad.yaml, line", True),
    # a domain in mm beside a tank in m: the build sat in its 1.2e9 sites for an hour, unsaid
    ("domain_mostly_empty", {"scene": {"domain": {"min": [0.0, 0.0], "max": [2000.0, 1500.0]}}},
     "the domain, 2000 x 1500 m, holds 1.2e+09 lattice sites at l0 = 0.05 m", True),
    # an obstacle typed in mm (a sill at 200..300): it built no wall particle, and the run went on without it
    ("solid_beyond_the_domain", {"scene": {"solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
                                                      {"type": "box", "min": [200.0, 0.0], "max": [300.0, 50.0]}]}},
     "the box spans [200, 300] m along x, wholly beyond the domain [0, 0.5]", True),
    ("solid_part_below_the_domain", {"scene": {"solids": [
        {"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
        {"type": "union", "parts": [{"type": "box", "min": [0.1, -3.0], "max": [0.2, -2.0]}]}]}},
     "scene.solids.1 (bad.yaml, line", True),
    # the water placed in the obstacle: the build took it all out, and the run stepped its walls alone
    ("fluid_inside_a_solid", {"scene": {"solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
                                                   {"type": "box", "min": [0.0, 0.0], "max": [0.5, 0.6]}]}},
     "every lattice site of the fluid box lies inside scene.solids", True),
    # a comma split the gauges.csv header and the ROS 2 label into one column too many
    ("gauge_name_with_a_comma", {"scene": {"gauges": [{"name": "P1,P2", "position": [0.2]}]}},
     "scene.gauges.0.name (bad.yaml, line", True),
    # two outputs on one file: the second to open truncated the first, and both wrote rows into it
    ("two_outputs_one_file", {"outputs": [{"type": "gauges_csv"}, {"type": "gauges_csv", "every_s": 0.01}]},
     "outputs.1.file (bad.yaml, line", True),
    ("output_over_the_summary", {"outputs": [{"type": "gauges_csv", "file": "summary.json"}]},
     "where the run itself writes 'summary.json'", True),
    ("output_over_an_added_one", {"outputs": [{"type": "snapshots_npz", "directory": "gauges.csv"}]},
     "where the gauges_csv output the run adds for scene.gauges writes 'gauges.csv'", True),
    ("output_inside_another", {"outputs": [{"type": "snapshots_npz", "directory": "out"},
                                           {"type": "gauges_csv", "file": "out/gauges.csv"}]},
     "where outputs.0 ('snapshots_npz') writes 'out'", True),
    ("output_in_the_reports_folder", {"outputs": [{"type": "vtk", "directory": "report"}]},
     "where `mpsframe report` (its default folder) writes 'report'", True),
    ("output_beyond_the_run_dir", {"outputs": [{"type": "gauges_csv", "file": "../gauges.csv"}]},
     "'../gauges.csv' is not inside the run directory", True),
    # a colour map upside down, or one colour for every point
    ("color_range_reversed", {"outputs": [{"type": "rerun", "color_range": [5.0, 1.0]}]},
     "color_range [5.0, 1.0] must be [low, high] with low < high", True),
    # rerun refused it at the open, and printed its own exception after the refusal
    ("empty_application_id", {"outputs": [{"type": "rerun", "application_id": ""}]},
     "outputs.0.application_id (bad.yaml, line", True),
    # a data set of empty files, one a frame
    ("vtk_of_no_particles", {"outputs": [{"type": "vtk", "cloud_types": []}]}, "outputs.0.cloud_types (bad.yaml, line", True),
    ("vtk_basename_with_a_slash", {"outputs": [{"type": "vtk", "basename": "a/b"}]},
     "'a/b' may hold only letters, digits", True),
    # refused before the run, not when the ros2 sink opens, nor at a replay of the recording
    ("topic_prefix_with_a_space", {"outputs": [{"type": "mcap", "topic_prefix": "/my run"}]},
     "outputs.0.topic_prefix (bad.yaml, line", True),
    ("node_name_with_a_space", {"outputs": [{"type": "ros2", "node_name": "my node"}]},
     "'my node' is not a ROS 2 node name", True),
    # a parameter expression that cannot give a number: a traceback, or a hang at 10**10**10, before
    ("parameter_divides_by_zero", {"parameters": {"a": 0.0},
                                   "scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, "=0.25 / a"]}]}},
     "scene.fluid.0.max.1 (bad.yaml, line", True),
    ("parameter_too_large", {"scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, "=10 ** 10 ** 10"]}]}},
     "'=10 ** 10 ** 10' is too large for a number", True),
    ("parameter_complex", {"parameters": {"a": -0.25}, "scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, "=a ** 0.5"]}]}},
     "not a finite real number", True),
    ("parameter_unknown", {"scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, "=depth"]}]}},
     "'=depth' names 'depth', which is not in parameters (none defined)", True),
    ("parameter_call", {"scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, "=abs(0.5)"]}]}},
     "may use only numbers, parameters and + - * / **", True),
    # a window under l0 can stand between two lattice columns: a 0.2 m deep column read 0 m
    ("gauge_window_under_l0", {"scene": {"gauge_window": 0.1}}, "scene.gauge_window (bad.yaml, line", True),
    ("probe_radius_under_l0", {"scene": {"probe_radius": 0.5}}, "scene.probe_radius (bad.yaml, line", True),
    # a sensor meant on a wall's face, placed by its far side: its series read nothing for the whole run
    ("probe_deep_in_a_solid", {"scene": {"solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
                                                    {"type": "box", "min": [0.1, 0.0], "max": [0.4, 0.4]}],
                                         "probes": [{"name": "p", "position": [0.25, 0.2]}]}},
     "probe 'p' at [0.25, 0.2] stands 0.15 m inside a solid, deeper than its radius 0.1 m", True),
    # a gauge set inside a pier that stands the domain's whole height: it read 0 m for the whole run
    ("gauge_inside_a_solid", {"scene": {"solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
                                                   {"type": "box", "min": [0.1, 0.0], "max": [0.4, 1.5]}]}},
     "gauge 'mid' at [0.25] stands inside the solids over the domain's whole height", True),
    ("section_inside_a_solid", {"scene": {"solids": [{"type": "tank", "min": [0.0, 0.0], "max": [0.5, 1.0]},
                                                     {"type": "box", "min": [0.1, 0.0], "max": [0.4, 1.5]}],
                                          "gauges": [], "sections": [{"name": "s", "position": [0.25]}]}},
     "section 's' at [0.25] stands inside the solids over the domain's whole height", True),
    ("probe_wrong_dimension", {"scene": {"probes": [{"name": "p", "position": [0.1]}]}},
     "probe 'p' position has 1 coordinates; a 2D scene needs 2", True),
    ("bad_probe_reference", {"scene": {"probes": [{"name": "p", "position": [0.5, 0.1], "reference": "nope:P1"}]}},
     "scene.probes.0.reference", False),
    ("pressure_sink_without_probes", {"outputs": [{"type": "pressures_csv"}]},
     "the output 'pressures_csv' writes probe series only, and scene.probes is empty", True),
    ("topic_pressures_without_probes", {"outputs": [{"type": "mcap", "pressures": True}]},
     "outputs.0.pressures (bad.yaml, line", True),
    ("bad_front_reference", {"report": {"front": {"reference": "martin_moyce_1952:G4"}}},
     "report.front.reference", False),
    ("bad_height_reference", {"report": {"front": {"reference": "martin_moyce_1952:front_a2.25in_table",
                                                   "height_reference": "martin_moyce_1952:front_a2.25in_table"}}},
     "report.front.height_reference", False),
    ("bad_clock_gauge", {"report": {"clock_gauge": "no_such_gauge"}}, "report.clock_gauge", False),
    ("front_range_reversed", {"report": {"front": {"reference": "martin_moyce_1952:front_a2.25in_table",
                                                   "T_min": 2.0, "T_max": 1.0}}}, "T_max", True),
]


def _main(capsys, argv):
    code = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err
    return code, err


@pytest.mark.parametrize("command", ["run", "check"])
@pytest.mark.parametrize("case,changes,needle,has_line", BAD_VALUES, ids=[c[0] for c in BAD_VALUES])
def test_bad_config_value(tmp_path, monkeypatch, capsys, mps, command, case, changes, needle, has_line):
    monkeypatch.chdir(tmp_path)
    path = mps.write_scene(tmp_path / "bad.yaml", mps.tiny_scene_dict(**changes))
    argv = [command, path] + (["--out", tmp_path / "run"] if command == "run" else [])
    code, err = _main(capsys, argv)
    assert code == 2
    msg = mps.assert_one_paragraph_error(err)
    assert needle in msg
    if has_line:
        assert "bad.yaml, line " in msg
    assert not (tmp_path / "run").exists()
    assert not (tmp_path / "runs").exists()


def test_unknown_stage_lists_valid_names(tmp_path, capsys, mps):
    path = mps.write_scene(tmp_path / "bad.yaml", mps.tiny_scene_dict(numerics={"stages": {"solver": {"type": "gauss"}}}))
    code, err = _main(capsys, ["check", path])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "unknown solver type 'gauss'" in msg
    assert "cg (built-in)" in msg and "bicgstab" in msg


def test_unknown_stage_parameter_lists_the_stages_parameters(tmp_path, capsys, mps):
    scene = mps.tiny_scene_dict(numerics={"stages": {"solver": {"type": "pbicgstab", "sweeps": 2}}})
    code, err = _main(capsys, ["check", mps.write_scene(tmp_path / "bad.yaml", scene)])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "numerics.stages.solver.sweeps" in msg and "The solver 'pbicgstab' takes: rtol, maxiter, parallel_nonzeros." in msg
    assert "whole section" not in msg  # the type came from the file, not from --set


def test_set_stage_type_that_leaves_old_parameters_says_how_to_switch(tmp_path, capsys, mps):
    scene = mps.tiny_scene_dict(numerics={"stages": {"solver": {"type": "pbicgstab_multigrid", "sweeps": 2}}})
    path = mps.write_scene(tmp_path / "scene.yaml", scene)
    code, err = _main(capsys, ["check", path, "--set", "numerics.stages.solver.type=pbicgstab"])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "numerics.stages.solver.sweeps" in msg
    assert '--set "numerics.stages.solver={type: pbicgstab}"' in msg
    # and the form it suggests is accepted
    assert _main(capsys, ["check", path, "--set", "numerics.stages.solver={type: pbicgstab}"])[0] == 0


@pytest.mark.parametrize("override,needle", [
    ("numerics.l0", "must look like key.path=value"),
    ("numerics.l0=[1,", "not valid YAML"),
    ("numerics.bogus=1", "numerics.bogus"),
    ("numerics.l0=-0.05", "numerics.l0"),
    ("scene.fluid.7.min=[0, 0]", "not an index"),
    ("scene.name.x=1", "is a value, not a section"),
])
def test_bad_set(tmp_path, monkeypatch, capsys, mps, tiny_scene, override, needle):
    monkeypatch.chdir(tmp_path)
    code, err = _main(capsys, ["run", tiny_scene, "--set", override])
    assert code == 2
    assert needle in mps.assert_one_paragraph_error(err)
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("override,needle", [
    ("numerics.l0=abc", "numerics.l0 (from --set 'numerics.l0=abc')"),
    ("numerics.stages.solver.type=gauss", "numerics.stages.solver.type (from --set 'numerics.stages.solver.type=gauss')"),
    ("numerics.stages.solver={type: cg, rtol: -1}", "numerics.stages.solver.rtol (from --set 'numerics.stages.solver="),
])
def test_a_bad_value_from_set_is_blamed_on_the_set_not_on_a_line_of_the_file(tmp_path, capsys, mps, override, needle):
    path = mps.write_scene(tmp_path / "scene.yaml", mps.tiny_scene_dict(numerics={"stages": {"solver": {"type": "cg"}}}))
    code, err = _main(capsys, ["check", path, "--set", override])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert needle in msg
    assert "scene.yaml, line" not in msg  # the file's line holds another value


def test_missing_file(tmp_path, monkeypatch, capsys, mps):
    monkeypatch.chdir(tmp_path)
    code, err = _main(capsys, ["run", tmp_path / "nowhere.yaml"])
    assert code == 2
    assert "nowhere.yaml does not exist" in mps.assert_one_paragraph_error(err)
    assert list(tmp_path.iterdir()) == []


def test_a_file_that_is_not_utf8_is_refused(tmp_path, capsys, mps):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("scene: {name: r\u00e9servoir}\n".encode("latin-1"))
    code, err = _main(capsys, ["check", path])
    assert code == 2
    assert "latin1.yaml is not UTF-8 text: byte 15 is 0xe9" in mps.assert_one_paragraph_error(err)


@pytest.mark.parametrize("text,needle", [
    ("scene: {name: tiny}\nnumerics: {l0: 0.05}\nscene: {name: other}\n",
     "the key scene is given twice, at line 1 and at line 3"),
    ("scene:\n  name: tiny\n  dimension: 2\n  name: other\n", "the key scene.name is given twice, at line 2 and at line 4"),
    ("scene: " + "[" * 5000 + "]" * 5000 + "\n", "nest too deeply to read"),
], ids=["top_level_key", "key_in_a_section", "nested_5000_deep"])
def test_a_key_given_twice_or_nesting_past_the_parser_is_refused(tmp_path, capsys, mps, text, needle):
    """YAML keeps the last of two equal keys without a word (an edit that set the value
    twice would run with one of them); a file nested 5,000 deep ended in RecursionError."""
    path = mps.write_scene(tmp_path / "twice.yaml", text=text)
    code, err = _main(capsys, ["check", path])
    assert code == 2
    assert needle in mps.assert_one_paragraph_error(err)


def test_malformed_yaml_in_process(tmp_path, capsys, mps):
    path = mps.write_scene(tmp_path / "broken.yaml", text="scene:\n  name: [tiny\nnumerics: {l0: 0.05}\n")
    code, err = _main(capsys, ["check", path])
    assert code == 2
    msg = mps.assert_one_paragraph_error(err)
    assert "malformed YAML at line" in msg


def test_existing_out_dir_refused(tmp_path, capsys, mps, tiny_scene):
    out = tmp_path / "taken"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    code, err = _main(capsys, ["run", tiny_scene, "--out", out])
    assert code == 2
    assert "--overwrite" in mps.assert_one_paragraph_error(err)
    code, err = _main(capsys, ["run", tiny_scene, "--out", out, "--overwrite"])
    assert code == 2
    assert "does not look like a previous run directory" in mps.assert_one_paragraph_error(err)
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


# -- the same through a real process: exit status, stderr, nothing on disk ------------------------
def test_subprocess_malformed_yaml(tmp_path, mps):
    path = mps.write_scene(tmp_path / "broken.yaml", text="scene: {name: tiny\nrun: [1, 2\n")
    r = mps.run_cli("run", path, "--out", tmp_path / "out", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    msg = mps.assert_one_paragraph_error(r.stderr)
    assert "malformed YAML" in msg and "line" in msg
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.yaml"]


def test_subprocess_unknown_stage(tmp_path, mps):
    path = mps.write_scene(tmp_path / "bad.yaml", mps.tiny_scene_dict(numerics={"stages": {"gradient": {"type": "magic"}}}))
    r = mps.run_cli("run", path, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    msg = mps.assert_one_paragraph_error(r.stderr)
    assert "numerics.stages.gradient.type (bad.yaml, line" in msg and "conservative" in msg
    assert r.stdout == ""
    assert not (tmp_path / "runs").exists()


def test_corrected_laplacian_with_a_symmetric_solver_is_refused(tmp_path, mps):
    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.config import ConfigError

    path = mps.write_scene(tmp_path / "s.yaml", mps.tiny_scene_dict(numerics={"l0": 0.05, "dt": 0.002, "laplacian": "corrected"}))
    with pytest.raises(ConfigError, match="numerics.laplacian .*bicgstab"):
        resolve_file(path)
    resolve_file(path, ["numerics.stages.solver.type=bicgstab"])  # accepted


@pytest.mark.parametrize("changes,needle", [
    ({"run": {"end_tim": 1.0}}, "run.end_tim (bad.yaml, line"),
    ({"scene": {"fluid": [{"min": [0.0, 0.0], "max": [0.5, 0.5], "fil": "volume"}]}}, "did you mean 'fill'?"),
    ({"numerics": {"re_laplace": 2.1}}, "did you mean 're_laplacian'?"),
    ({"numerics": {"stages": {"solver": {"type": "cg", "rtl": 1e-6}}}}, "did you mean 'rtol'?"),
    ({"outputs": [{"type": "gauges_csv", "evry_s": 0.1}]}, "did you mean 'every_s'?"),
    ({"numerics": {"stages": {"solver": {"type": "bicgstb"}}}}, "did you mean 'bicgstab'?"),
])
def test_a_misspelled_key_or_name_gets_the_closest_valid_one(tmp_path, capsys, mps, changes, needle):
    code, err = _main(capsys, ["check", mps.write_scene(tmp_path / "bad.yaml", mps.tiny_scene_dict(**changes))])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert needle in msg


def test_an_unknown_key_of_a_solid_from_set_is_blamed_on_the_set(tmp_path, capsys, mps):
    # pydantic puts the solid's type into the location (scene.solids.0.tank.mx); the
    # message spells the key as the file and the --set do
    code, err = _main(capsys, ["check", mps.write_scene(tmp_path / "scene.yaml", mps.tiny_scene_dict()),
                               "--set", "scene.solids.0.mx=1"])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "scene.solids.0.mx (from --set 'scene.solids.0.mx=1'): unknown key; did you mean 'max'?" in msg


def test_a_whole_solid_refused_over_a_key_from_set_names_the_set_too(tmp_path, capsys, mps):
    # min below max is checked on the solid as a whole; the max that broke it came from --set
    path = mps.write_scene(tmp_path / "scene.yaml", mps.tiny_scene_dict())
    code, err = _main(capsys, ["check", path, "--set", "scene.solids.0.max=[-1.0, 1.0]"])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "scene.solids.0 (scene.yaml, line " in msg
    assert "; with --set 'scene.solids.0.max=[-1.0, 1.0]'): min" in msg


def test_an_unknown_key_with_no_close_one_gets_no_guess(tmp_path, capsys, mps):
    code, err = _main(capsys, ["check", mps.write_scene(tmp_path / "bad.yaml", mps.tiny_scene_dict(run={"zzzz": 1}))])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "run.zzzz" in msg and "did you mean" not in msg and "check its spelling" in msg


def test_a_misspelled_sink_parameter_is_one_paragraph_not_a_traceback(tmp_path, capsys, mps):
    # until the thirtieth session the hint asked the sink for a stage's `kind` and crashed
    scene = mps.tiny_scene_dict(outputs=[{"type": "snapshots_npz", "compresed": True}])
    code, err = _main(capsys, ["check", mps.write_scene(tmp_path / "bad.yaml", scene)])
    msg = mps.assert_one_paragraph_error(err)
    assert code == 2
    assert "outputs.0.compresed" in msg and "The sink 'snapshots_npz' takes:" in msg and "compressed" in msg


def test_a_large_domain_an_inflow_fills_is_not_refused_as_empty(tmp_path, mps):
    """The share of the sites the fluid fills counts what the inflows bring by the end: a
    channel fed through its face is not a domain given in mm.  1e9 sites here (a channel
    of 600 km at l0 = 0.02 m, 0.6 m high), fed with 2e7 particles' worth (1 %) or with
    a hundredth of that."""
    import inflow_scenes
    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.config import ConfigError

    def scene(discharge):
        data = inflow_scenes.channel(2, 0.02, velocity=None, discharge=discharge, length=600_000.0, end_time=1.0,
                                     sections=())
        return inflow_scenes.write(tmp_path / f"fed_{discharge:g}.yaml", data)

    assert resolve_file(scene(8_000.0)).config.scene.inflows  # 8,000 m^2 by t = 1 s: 2e7 particles
    with pytest.raises(ConfigError, match="the fluid fills 0.0.* % of them"):
        resolve_file(scene(80.0))

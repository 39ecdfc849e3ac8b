"""A stage or sink chosen by its bare name (``kernel: koshizuka``, ``outputs: [gauges_csv]``)
is the section ``{type: name}`` with its default parameters (mpsframe/config/models.py,
NamedChoice), in the file, from ``--set``, and in the JSON schema."""
from __future__ import annotations

import json

from mpsframe import cli
from mpsframe.assembly.resolve import resolve_file
from mpsframe.config.models import Config, OutputChoice, StageChoice, Stages


def test_a_bare_stage_name_is_its_section():
    stages = Stages.model_validate({"kernel": "koshizuka", "solver": {"type": "cg", "rtol": 1e-6}})
    assert stages.kernel == StageChoice(type="koshizuka")
    assert stages.kernel.params() == {}
    assert stages.solver.params() == {"rtol": 1e-6}


def test_a_bare_sink_name_is_its_section():
    assert OutputChoice.model_validate("gauges_csv") == OutputChoice(type="gauges_csv")


def test_bare_names_in_a_file_resolve_to_those_stages_and_sinks(tmp_path, mps):
    scene = mps.tiny_scene_dict(numerics={"stages": {"kernel": "koshizuka", "solver": "pcg"}}, outputs=["gauges_csv"])
    res = resolve_file(mps.write_scene(tmp_path / "scene.yaml", scene))
    assert res.stages["kernel"].name == "koshizuka"
    assert res.stages["solver"].name == "pcg"
    assert [s.name for s in res.sinks] == ["gauges_csv"]


def test_set_reaches_into_a_stage_given_by_its_bare_name(tmp_path, mps):
    path = mps.write_scene(tmp_path / "scene.yaml", mps.tiny_scene_dict(numerics={"stages": {"solver": "pcg"}},
                                                                       outputs=["gauges_csv"]))
    res = resolve_file(path, ["numerics.stages.solver.rtol=1e-5", "outputs.0.every_s=0.004"])
    assert res.stages["solver"].name == "pcg" and res.stages["solver"].params.rtol == 1e-5
    assert res.sinks[0].params.every_s == 0.004
    res = resolve_file(path, ["numerics.stages.solver=cg"])
    assert res.stages["solver"].name == "cg"


def test_a_bare_name_that_is_no_stage_is_refused_with_the_valid_ones(tmp_path, capsys, mps):
    path = mps.write_scene(tmp_path / "bad.yaml", mps.tiny_scene_dict(numerics={"stages": {"kernel": "koshizka"}}))
    code = cli.main(["check", str(path)])
    msg = mps.assert_one_paragraph_error(capsys.readouterr().err)
    assert code == 2
    assert "numerics.stages.kernel.type (bad.yaml, line" in msg and "did you mean 'koshizuka'?" in msg


def test_the_schema_takes_a_section_or_a_bare_name():
    schema = json.loads(json.dumps(Config.model_json_schema()))
    stage = schema["$defs"]["StageChoice"]
    section, bare = stage["anyOf"]
    assert bare["type"] == "string"
    assert section["type"] == "object" and "required" not in section  # a slot may leave out its type
    output_section, output_bare = schema["$defs"]["OutputChoice"]["anyOf"]
    assert output_bare["type"] == "string" and output_section["required"] == ["type"]

"""The JSON schema `mpsframe schema` prints (mpsframe/config/schema.py), read by a
standard validator: every shipped config passes it, parameter expressions included
(pydantic's own schema marked each '=...' of 8 of the 13 configs as an error), and it
still refuses what the loader refuses."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from mpsframe import cli

jsonschema = pytest.importorskip("jsonschema")

CONFIGS = sorted((Path(__file__).resolve().parents[2] / "configs").glob("*.yaml"))


@pytest.fixture(scope="module")
def validator():
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert cli.main(["schema"]) == 0
    schema = json.loads(out.getvalue())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_every_shipped_config_passes_the_schema(validator, path):
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
    assert errors == []


@pytest.mark.parametrize("change, where", [
    (lambda d: d["numerics"].update(l0="0.005"), ["numerics", "l0"]),  # a string, not '=...'
    (lambda d: d["numerics"].update(l00=0.005), ["numerics"]),  # an unknown key
    (lambda d: d["scene"].update(dimension=4), ["scene", "dimension"]),
    (lambda d: d["run"].update(end_time=[1.0]), ["run", "end_time"]),
])
def test_the_schema_still_refuses_what_the_loader_refuses(validator, change, where):
    data = yaml.safe_load((Path(__file__).resolve().parents[2] / "configs" / "collapse2d.yaml").read_text())
    assert not list(validator.iter_errors(data))
    change(data)
    errors = list(validator.iter_errors(data))
    assert errors and any(list(e.absolute_path)[:len(where)] == where for e in errors)


def test_an_expression_validates_where_a_number_does(validator):
    data = yaml.safe_load((Path(__file__).resolve().parents[2] / "configs" / "collapse2d.yaml").read_text())
    data["parameters"] = {"a": 0.1}
    data["scene"]["fluid"][0]["max"] = ["=a", "=2 * a"]
    data["numerics"]["l0"] = "=a / 20"
    assert not list(validator.iter_errors(data))

"""The keys valid at a place in a scene file, and the closest one to a misspelled key
(mpsframe/config/key_names.py): the "did you mean" of an unknown-key error."""
from __future__ import annotations

from mpsframe.config.key_names import closest, did_you_mean, keys_at, without_tags
from mpsframe.config.models import Config, FluidBox, Run


def test_keys_of_a_section_are_its_models_fields():
    assert keys_at(Config, ("run",)) == list(Run.model_fields)
    assert "end_time" in keys_at(Config, ("run",))


def test_a_list_index_leads_to_the_items_model():
    assert keys_at(Config, ("scene", "fluid", 0)) == list(FluidBox.model_fields)
    assert "fill" in keys_at(Config, ("scene", "fluid", 3))


def test_a_discriminated_union_is_walked_through_its_tag():
    # pydantic puts the solid's type into the location: scene.solids.0.tank.<key>
    keys = keys_at(Config, ("scene", "solids", 0, "tank"))
    assert {"min", "max", "type"} <= set(keys)


def test_the_tag_is_left_out_of_the_location_the_file_spells():
    assert without_tags(Config, ("scene", "solids", 0, "tank", "bogus")) == ("scene", "solids", 0, "bogus")
    assert without_tags(Config, ("scene", "solids", 2, "bed_profile", "points")) == ("scene", "solids", 2, "points")
    # a key that is no tag stays, even where the walk is at a union
    assert without_tags(Config, ("scene", "solids", 0, "bogus")) == ("scene", "solids", 0, "bogus")
    assert without_tags(Config, ("run", "end_tim")) == ("run", "end_tim")
    # and the tagged member's keys are the ones offered
    assert "points" in keys_at(Config, ("scene", "solids", 0, "bed_profile"))
    assert "points" not in keys_at(Config, ("scene", "solids", 0, "tank"))


def test_an_optional_section_is_walked_through_none():
    # numerics.stages holds the slots; Config.report is a model with optional parts
    assert "solver" in keys_at(Config, ("numerics", "stages"))
    assert "front" in keys_at(Config, ("report",))


def test_a_place_with_no_model_gives_no_keys():
    assert keys_at(Config, ("numerics", "l0")) == []


def test_closest_finds_a_misspelling_and_nothing_for_a_stranger():
    assert closest("end_tim", keys_at(Config, ("run",))) == "end_time"
    assert closest("re_laplace", keys_at(Config, ("numerics",))) == "re_laplacian"
    assert closest("rtl", ["rtol", "maxiter", "sweeps", "omega"]) == "rtol"
    assert closest("zzzz", keys_at(Config, ("run",))) is None
    assert did_you_mean("zzzz", ["end_time"]) == ""
    assert did_you_mean("end_tim", ["end_time"]) == " did you mean 'end_time'?"

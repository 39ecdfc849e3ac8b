"""The registry when a built-in module cannot be imported (a dependency that does not fit),
and when a plugin takes a built-in's name."""
from __future__ import annotations

import sys
import textwrap

import pytest
from pydantic import BaseModel, ConfigDict

from mpsframe.registry import Registry, RegistryError


@pytest.fixture
def modules(tmp_path, monkeypatch):
    """Two importable modules: one registers the stage 'good' of kind 'thing', the other
    fails at import as pyamg 5.0 does under numpy 2 (``np.deprecate`` is gone)."""
    (tmp_path / "reg_good_module.py").write_text(textwrap.dedent("""
        from pydantic import BaseModel, ConfigDict
        from test_registry_target import THINGS

        @THINGS.register
        class Good:
            name = "good"
            class Params(BaseModel):
                model_config = ConfigDict(extra="forbid")
    """))
    (tmp_path / "reg_broken_module.py").write_text("import numpy\nnumpy.deprecate_that_is_gone\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield
    for name in ("reg_good_module", "reg_broken_module", "test_registry_target"):
        sys.modules.pop(name, None)


def _registry(monkeypatch, builtin_modules):
    things = Registry("thing", builtin_modules)
    target = type(sys)("test_registry_target")
    target.THINGS = things
    monkeypatch.setitem(sys.modules, "test_registry_target", target)
    return things


def test_every_lookup_names_the_module_that_failed_and_why(modules, monkeypatch):
    things = _registry(monkeypatch, ("reg_good_module", "reg_broken_module"))
    for _ in range(2):  # the second lookup must not report 'good' as all there is
        with pytest.raises(RegistryError) as caught:
            things.get("good")
        message = str(caught.value)
        assert "built-in thing module reg_broken_module failed to import" in message
        assert "AttributeError" in message and "deprecate_that_is_gone" in message
        assert "unknown" not in message


def test_a_registry_whose_modules_import_lists_them(modules, monkeypatch):
    things = _registry(monkeypatch, ("reg_good_module",))
    assert things.names() == ["good"]
    assert things.origin_of("good") == "built-in"


def test_a_plugin_taking_a_built_in_name_is_blamed_before_the_built_ins_load(modules, monkeypatch):
    """The built-ins load at the first lookup; a plugin registering before it took the
    name, and the built-in's own import was then refused as a broken installation."""
    things = _registry(monkeypatch, ("reg_good_module",))

    class Impostor:
        name = "good"

        class Params(BaseModel):
            model_config = ConfigDict(extra="forbid")

    with pytest.raises(RegistryError) as caught:
        things.register(Impostor, origin="plugin file impostor.py")
    assert str(caught.value) == ("thing 'good' from plugin file impostor.py clashes with the built-in one; "
                                 "pick another name")
    assert things.origin_of("good") == "built-in" and things.get("good") is not Impostor


def test_a_params_model_that_allows_unknown_keys_is_refused(monkeypatch):
    things = _registry(monkeypatch, ())

    class Loose:
        name = "loose"

        class Params(BaseModel):
            model_config = ConfigDict(extra="allow")

    with pytest.raises(RegistryError, match="extra='forbid'"):
        things.register(Loose)


def test_the_cli_names_a_dependency_that_fails_to_import(tmp_path, tiny_scene, mps):
    """What a user sees when pyamg does not fit numpy (pyamg 5.0 under numpy 2): one
    paragraph that names the module and the cause, exit 2, where a traceback came before."""
    shadow = tmp_path / "shadow"
    shadow.mkdir()
    (shadow / "pyamg.py").write_text('raise AttributeError("`np.deprecate` was removed in the NumPy 2.0 release")\n')
    r = mps.run_cli("check", tiny_scene, env={"PYTHONPATH": str(shadow)})
    assert r.returncode == 2, r.stderr
    msg = mps.assert_one_paragraph_error(r.stderr)
    assert "built-in solver module mpsframe.stages.solver.amg failed to import: AttributeError" in msg
    assert "np.deprecate" in msg and "reinstall" in msg


def test_the_cli_blames_a_plugin_file_that_takes_a_built_in_name(tmp_path, tiny_scene, mps):
    """In a fresh process, where no built-in stage has loaded yet: one paragraph naming
    the plugins entry and the name, exit 2; before, the built-in kernel's module was said
    to have failed to import and the user was told to reinstall mpsframe."""
    (tmp_path / "takes_koshizuka.py").write_text(textwrap.dedent("""
        from mpsframe.stages.base import Stage
        from mpsframe.stages.registry import register

        @register
        class Koshizuka(Stage):
            kind = "kernel"
            name = "koshizuka"
    """))
    r = mps.run_cli("check", tiny_scene, "--set", f"plugins=[{tmp_path / 'takes_koshizuka.py'}]")
    assert r.returncode == 2, r.stderr
    msg = mps.assert_one_paragraph_error(r.stderr)
    assert "plugins.0" in msg
    assert "kernel 'koshizuka' from plugin file takes_koshizuka.py clashes with the built-in one" in msg
    assert "reinstall" not in msg

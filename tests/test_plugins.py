"""A scene naming ``plugins: [plugins/wendland_kernel.py]`` and ``kernel: {type: wendland}``:
the plugin is listed by ``stages`` with its origin, shown by ``check`` and ``info``, and
actually runs a few steps; an unknown type lists the valid names, plugin ones included."""
from __future__ import annotations

import pytest

from mpsframe import cli
from mpsframe.assembly import rundir
from mpsframe.assembly.resolve import resolve_file
from mpsframe.assembly.run import run_simulation
from mpsframe.config.loader import load_config


@pytest.fixture
def wendland_scene(tmp_path, mps):
    data = mps.tiny_scene_dict(plugins=[str(mps.PLUGINS / "wendland_kernel.py")],
                               numerics={"stages": {"kernel": {"type": "wendland"}}})
    return mps.write_scene(tmp_path / "wendland.yaml", data)


def test_stages_lists_plugin_with_origin(capsys, wendland_scene, mps):
    assert cli.main(["stages", "kernel", "--config", str(wendland_scene)]) == 0
    out = capsys.readouterr().out
    assert "  wendland  [plugin file wendland_kernel.py]" in out
    assert "  singularity_free  [built-in]" in out
    assert cli.main(["info", "kernel.wendland", "--plugin", str(mps.PLUGINS / "wendland_kernel.py")]) == 0
    info = capsys.readouterr().out
    assert "Wendland C2" in info and "(1 - r/re)^4 (1 + 4 r/re)" in info and "parameters:" in info


def test_check_shows_plugin_kernel(capsys, wendland_scene):
    assert cli.main(["check", str(wendland_scene)]) == 0
    out = capsys.readouterr().out
    assert "kernel       wendland" in out and "[plugin file wendland_kernel.py]" in out


def test_plugin_kernel_runs(tmp_path, wendland_scene):
    res = resolve_file(wendland_scene)
    assert res.stages["kernel"].name == "wendland"
    summary = run_simulation(res, rundir.create_run_dir(tmp_path / "w"), progress=False, max_steps=2)
    assert summary["steps"] == 2 and summary["stages"]["kernel"] == "wendland"
    assert "wendland" in (tmp_path / "w" / "config.resolved.yaml").read_text()


def test_relative_plugin_path_and_name_clash(tmp_path, capsys, mps, monkeypatch):
    """A relative entry of the scene file is found beside it, one typed with --set from
    the current directory (as --out is); a second file registering the same name is a
    clash, reported as a config error naming the plugins entry."""
    import shutil

    (tmp_path / "cases").mkdir()
    (tmp_path / "here").mkdir()
    shutil.copy(mps.PLUGINS / "wendland_kernel.py", tmp_path / "cases" / "wendland_kernel.py")
    shutil.copy(mps.PLUGINS / "wendland_kernel.py", tmp_path / "here" / "typed_kernel.py")
    scene = mps.write_scene(tmp_path / "cases" / "rel.yaml", mps.tiny_scene_dict(
        plugins=["wendland_kernel.py"], numerics={"stages": {"kernel": {"type": "wendland"}}}))
    beside = mps.run_cli("check", scene, cwd=tmp_path / "here")  # its own process: its own registry
    assert beside.returncode == 0 and "[plugin file wendland_kernel.py]" in beside.stdout, beside.stderr
    monkeypatch.chdir(tmp_path / "here")
    typed = load_config(scene, ["plugins=[typed_kernel.py]"])[0]
    assert typed.plugins == [str(tmp_path / "here" / "typed_kernel.py")]
    code = cli.main(["check", str(scene), "--set", f"plugins=[{mps.PLUGINS / 'wendland_kernel.py'}, typed_kernel.py]"])
    err = capsys.readouterr().err
    assert code == 2
    msg = mps.assert_one_paragraph_error(err)
    assert "plugins.1" in msg and "kernel 'wendland'" in msg and "clashes" in msg


def test_unknown_type_lists_valid_names(tmp_path, capsys, mps, wendland_scene):
    code = cli.main(["check", str(wendland_scene), "--set", "numerics.stages.kernel.type=wendlandd"])
    msg = mps.assert_one_paragraph_error(capsys.readouterr().err)
    assert code == 2
    assert "unknown kernel type 'wendlandd'" in msg
    assert "singularity_free (built-in)" in msg and "wendland (plugin file wendland_kernel.py)" in msg


def test_a_plugin_that_exits_at_import_is_a_config_error(tmp_path, capsys, mps):
    """sys.exit() at a plugin's top level ended mpsframe with that status and no word."""
    (tmp_path / "quits.py").write_text("import sys\nsys.exit(3)\n")
    scene = mps.write_scene(tmp_path / "quits.yaml", mps.tiny_scene_dict(plugins=["quits.py"]))
    code = cli.main(["check", str(scene)])
    msg = mps.assert_one_paragraph_error(capsys.readouterr().err)
    assert code == 2
    assert "plugins.0" in msg and "quits.py called sys.exit(3) at import" in msg


@pytest.mark.parametrize("entry, write, needle", [
    # a file of helpers, or a stage whose @register was forgotten: listed to no effect
    ("helpers.py", lambda p: p.write_text("def helper():\n    return 1\n"), "helpers.py registered no stage or sink"),
    # a folder of plugins: it said "does not exist"
    ("plugins_dir", lambda p: p.mkdir(), "plugins_dir is a directory; name the Python file"),
])
def test_a_plugin_entry_that_registers_nothing_is_refused(tmp_path, capsys, mps, entry, write, needle):
    write(tmp_path / entry)
    scene = mps.write_scene(tmp_path / "s.yaml", mps.tiny_scene_dict(plugins=[entry]))
    code = cli.main(["check", str(scene)])
    msg = mps.assert_one_paragraph_error(capsys.readouterr().err)
    assert code == 2
    assert "plugins.0" in msg and needle in msg


@pytest.mark.parametrize("name, body, needle", [
    ("wide", "return 1.0 if r <= 2.0 * re else 0.0", "gives W(1 re) = 1, where a weight vanishes at re and beyond"),
    ("rising", "return r / re if r < re else 0.0", "where a weight does not increase with r"),
    ("negative", "return -1.0 if r < re else 0.0", "where a weight is finite and non-negative"),
    # a weight left uncompiled passed the checks above in Python, then the build's numba
    # call failed on it: a traceback
    ("python", "return 1.0 - r / re if r < re else 0.0", "built function weight, not a numba function"),
])
def test_a_plugin_kernel_that_is_no_mps_weight_is_refused(tmp_path, capsys, mps, name, body, needle):
    """n0, lambda and every operator assume a weight that is non-negative, non-increasing
    and zero from re on; a plugin's that is not ran on as if it were."""
    compiled = "" if name == "python" else "@njit(KERNEL_SIGNATURE)\n"
    (tmp_path / "odd_kernel.py").write_text(
        "from numba import njit\n"
        "from mpsframe.core.signatures import KERNEL_SIGNATURE\n"
        "from mpsframe.stages.base import Stage\n"
        "from mpsframe.stages.registry import register\n\n\n"
        f"{compiled}def weight(r, re):\n    {body}\n\n\n"
        f"@register\nclass Odd(Stage):\n"
        f"    kind = 'kernel'\n    name = 'odd_{name}'\n\n"
        "    def build(self, ctx):\n        return weight\n")
    scene = mps.write_scene(tmp_path / "odd.yaml", mps.tiny_scene_dict(
        plugins=["odd_kernel.py"], numerics={"stages": {"kernel": {"type": f"odd_{name}"}}}))
    code = cli.main(["check", str(scene)])
    msg = mps.assert_one_paragraph_error(capsys.readouterr().err)
    assert code == 2
    assert "numerics.stages.kernel" in msg and "(plugin file odd_kernel.py)" in msg and needle in msg

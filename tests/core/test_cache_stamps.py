"""A cached kernel is compiled again when an mpsframe file it imports changes
(mpsframe/core/cache_stamps.py), and is still loaded from numba's cache when none did.
numba alone keeps the old callee inside the cached caller (numba/numba#1833)."""
from __future__ import annotations

import importlib
import os
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import pytest
from numba.core.dispatcher import Dispatcher

import mpsframe
from mpsframe.core import cache_stamps
from mpsframe.core.cache_stamps import ImportClosureLocator, imported_files

CALLEE = """from numba import njit
OFFSET = {offset}

@njit(cache=True)
def shifted(x):
    return x + OFFSET
"""
CALLER = """from numba import njit
from mpsframe.core.stamp_probe_callee import shifted

@njit(cache=True)
def twice(x):
    return 2 * shifted(x)
"""
# a file outside the package, as a plugin is, that imports the package's kernel
PLUGIN = """from numba import njit
from mpsframe.core import stamp_probe_callee

@njit(cache=True)
def thrice(x):
    return 3 * stamp_probe_callee.shifted(x)
"""
PROBE = ("import plugin_probe; from mpsframe.core.stamp_probe_caller import twice; "
         "print(twice(1), plugin_probe.thrice(1), twice.stats.cache_hits[(numba.int64,)], "
         "plugin_probe.thrice.stats.cache_hits[(numba.int64,)])")


def _probe(root: Path, cache_dir: Path | None) -> tuple[int, int, int, int]:
    env = {**os.environ, "PYTHONPATH": str(root)}
    env.pop("NUMBA_CACHE_DIR", None)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    r = subprocess.run([sys.executable, "-c", "import numba; " + PROBE], cwd=root, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return tuple(int(v) for v in r.stdout.split())


@pytest.mark.parametrize("where", ["beside the source", "NUMBA_CACHE_DIR"])
def test_a_changed_callee_in_another_file_recompiles_its_cached_callers(tmp_path, where):
    # a copy of the package, so that one of its files can be changed
    root = tmp_path / "tree"
    package = root / "mpsframe"
    shutil.copytree(Path(mpsframe.__file__).parent, package,
                    ignore=shutil.ignore_patterns("__pycache__", "data"))
    (package / "core" / "stamp_probe_callee.py").write_text(CALLEE.format(offset=1))
    (package / "core" / "stamp_probe_caller.py").write_text(CALLER)
    (root / "plugin_probe.py").write_text(PLUGIN)
    cache_dir = tmp_path / "numba_cache" if where == "NUMBA_CACHE_DIR" else None

    assert _probe(root, cache_dir) == (4, 6, 0, 0)       # compiled
    assert _probe(root, cache_dir) == (4, 6, 1, 1)       # loaded from the cache
    (package / "core" / "stamp_probe_callee.py").write_text(CALLEE.format(offset=5))
    assert _probe(root, cache_dir) == (12, 18, 0, 0)     # the callers' files did not change
    assert _probe(root, cache_dir) == (12, 18, 1, 1)


def test_imported_files_follow_imports_through_the_package_and_leave_the_file_itself_out():
    root = cache_stamps.PACKAGE_ROOT
    names = {p.relative_to(root).as_posix() for p in imported_files(root / "core" / "ppe.py")}
    # ppe imports boundary, which imports operators, which imports kernels, fields, ...
    assert {"core/boundary.py", "core/operators.py", "core/kernels.py", "core/fields.py"} <= names
    assert "core/ppe.py" not in names
    assert all(not n.startswith("..") for n in names)
    assert imported_files(root / "core" / "moments.py") == ()  # imports nothing of mpsframe


def test_relative_imports_resolve_to_the_package_files(tmp_path, monkeypatch):
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    for name in ("__init__.py", "sub/__init__.py", "constants.py", "sub/callee.py"):
        (package / name).write_text("")
    (package / "sub" / "caller.py").write_text(
        "from .callee import f\nfrom .. import constants\nfrom ..sub import (\n    callee,\n)\n")
    monkeypatch.setattr(cache_stamps, "PACKAGE_ROOT", package)
    monkeypatch.setattr(cache_stamps, "PACKAGE_NAME", "pkg")
    names = {p.relative_to(package).as_posix() for p in imported_files(package / "sub" / "caller.py")}
    assert names == {"__init__.py", "sub/__init__.py", "sub/callee.py", "constants.py"}


def _cached_dispatchers():
    """Every numba dispatcher with an on-disk cache declared in mpsframe.core and mpsframe.stages
    (kernels compiled on first call make their cache then, long after the locator is in)."""
    import mpsframe.core
    import mpsframe.stages

    for package in (mpsframe.core, mpsframe.stages):
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            module = importlib.import_module(info.name)
            for value in vars(module).values():
                if (isinstance(value, Dispatcher) and value.py_func.__module__ == info.name
                        and value._cache.__class__.__name__ == "FunctionCache"):
                    yield info.name, value


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="no dispatchers without the JIT")
def test_every_cached_kernel_of_mpsframe_that_imports_the_package_has_the_stamp():
    checked = 0
    for module, dispatcher in _cached_dispatchers():
        imports = imported_files(dispatcher.py_func.__code__.co_filename)
        locator = dispatcher._cache._impl.locator
        assert isinstance(locator, ImportClosureLocator) == bool(imports), (module, dispatcher.py_func.__name__)
        checked += bool(imports)
    assert checked > 50


def test_an_unreadable_import_gives_a_stamp_no_cache_entry_has(tmp_path, monkeypatch):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "callee.py").write_text("X = 1\n")
    (package / "caller.py").write_text("from pkg.callee import X\n")
    monkeypatch.setattr(cache_stamps, "PACKAGE_ROOT", package)
    monkeypatch.setattr(cache_stamps, "PACKAGE_NAME", "pkg")
    files = imported_files(package / "caller.py")
    readable = cache_stamps.imports_stamp(files)
    (package / "callee.py").unlink()
    assert cache_stamps.imports_stamp(files) == (("callee.py", "unreadable"),) != readable

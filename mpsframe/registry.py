"""Name -> implementation registries, shared by stages and sinks.

Learned from OpenFOAM's run-time selection (a class registers itself under a stable
name; an unknown name is a fatal error that lists the valid ones) and pluggy (a plugin
is checked when it registers, not when it is first used).  Built-ins register through
the same path as third-party code: Python entry points in the group
``mpsframe.<kind>`` and Python files named in the YAML ``plugins:`` list.
"""
from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Generic, TypeVar

from pydantic import BaseModel

from mpsframe.config.key_names import did_you_mean

T = TypeVar("T")


class RegistryError(ValueError):
    """A name is unknown, taken twice, or an implementation is malformed."""


@dataclass(frozen=True)
class Entry(Generic[T]):
    name: str
    impl: T
    origin: str  # "built-in", "entry point <dist>", or a plugin file path


class Registry(Generic[T]):
    """Implementations of one kind (``kernel``, ``solver``, ``sink``...), by name.

    ``check`` validates an implementation at registration: it must carry a snake-case
    ``name`` and a pydantic ``Params`` model that forbids unknown keys.
    """

    def __init__(self, kind: str, builtin_modules: tuple[str, ...] = (), check: Callable[[Any], None] | None = None):
        self.kind = kind
        self.group = f"mpsframe.{kind}"
        self._builtin_modules = builtin_modules
        self._check = check
        self._entries: dict[str, Entry[T]] = {}
        self._loaded = False

    # -- registration -------------------------------------------------------------
    def register(self, impl: T, origin: str | None = None) -> T:
        """Register ``impl`` under ``impl.name``; usable as a class decorator."""
        name = getattr(impl, "name", None)
        if not isinstance(name, str) or not name or not name.replace("_", "a").isalnum() or name.lower() != name:
            raise RegistryError(f"{self.kind} implementation {impl!r} needs a snake-case string 'name'")
        params = getattr(impl, "Params", None)
        if not (isinstance(params, type) and issubclass(params, BaseModel)):
            raise RegistryError(f"{self.kind} '{name}' needs a pydantic 'Params' model")
        if params.model_config.get("extra") != "forbid":
            raise RegistryError(f"{self.kind} '{name}': its Params must set extra='forbid'")
        if self._check is not None:
            self._check(impl)
        origin = origin or (_origin_stack[-1] if _origin_stack else "built-in")
        if origin != "built-in":
            # the built-ins load lazily: without them here a plugin could take a built-in's
            # name, and the built-in's own import would then be blamed for the clash
            self._load_builtins_and_entry_points()
        old = self._entries.get(name)
        if old is not None and old.impl is not impl:
            theirs = "the built-in one" if old.origin == "built-in" else f"the one from {old.origin}"
            raise RegistryError(f"{self.kind} '{name}' from {origin} clashes with {theirs}; pick another name")
        self._entries[name] = Entry(name, impl, origin)
        _registered_by[origin] = _registered_by.get(origin, 0) + 1
        return impl

    def _load_builtins_and_entry_points(self) -> None:
        if self._loaded:
            return
        self._loaded = True  # before the imports: a module being imported may look names up
        # what registers while these load comes from them, even when a plugin file's
        # registration is what made them load (its name is on the stack below)
        _origin_stack.append("built-in")
        try:
            for mod in self._builtin_modules:
                try:
                    importlib.import_module(mod)
                except Exception as exc:  # a dependency too old or too new for this code, say
                    raise RegistryError(
                        f"built-in {self.kind} module {mod} failed to import: {type(exc).__name__}: {exc}. "
                        "The installation is broken or one of its dependencies does not fit the versions "
                        "pyproject.toml asks for; reinstall mpsframe (pip install -e .) in a fresh environment"
                    ) from exc
            for ep in importlib.metadata.entry_points(group=self.group):
                _origin_stack[-1] = f"entry point {ep.value}"
                try:
                    obj = ep.load()
                except Exception as exc:  # a broken third-party plugin must not hide the others
                    raise RegistryError(f"{self.kind} plugin entry point '{ep.name}' ({ep.value}) failed to load: {exc}") from exc
                if getattr(obj, "name", None) and obj not in [e.impl for e in self._entries.values()]:
                    self.register(obj)
        except BaseException:
            # not loaded: the next lookup fails the same way, instead of finding the names
            # of the modules before the broken one only ("unknown solver type 'pcg'")
            self._loaded = False
            raise
        finally:
            _origin_stack.pop()

    # -- lookup ---------------------------------------------------------------------
    def get(self, name: str) -> T:
        self._load_builtins_and_entry_points()
        try:
            return self._entries[name].impl
        except KeyError:
            raise RegistryError(
                f"unknown {self.kind} type '{name}';{did_you_mean(name, self.names())} valid: "
                + ", ".join(f"{e.name} ({e.origin})" for e in self.entries())
            ) from None

    def entries(self) -> list[Entry[T]]:
        self._load_builtins_and_entry_points()
        return sorted(self._entries.values(), key=lambda e: e.name)

    def names(self) -> list[str]:
        return [e.name for e in self.entries()]

    def origin_of(self, name: str) -> str:
        self.get(name)
        return self._entries[name].origin


_loaded_files: dict[Path, Any] = {}
_origin_stack: list[str] = []
_registered_by: dict[str, int] = {}  # how many implementations each origin registered


def load_plugin_file(path: Path) -> Any:
    """Import a plugin file once; its top level registers what it defines.

    Raises :class:`RegistryError` with the file name when it does not exist or fails.
    """
    path = Path(path).resolve()
    if path in _loaded_files:
        return _loaded_files[path]
    if path.is_dir():
        raise RegistryError(f"plugin file {path} is a directory; name the Python file that registers the stages")
    if not path.is_file():
        raise RegistryError(f"plugin file {path} does not exist")
    # a name stable across processes, so numba's cache can find the plugin's functions
    mod_name = f"mpsframe_plugin_{path.stem}_{zlib.crc32(str(path).encode()):08x}"
    spec = importlib.util.spec_from_file_location(mod_name, path)
    if spec is None or spec.loader is None:
        raise RegistryError(f"plugin file {path} cannot be imported")
    module = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = module
    origin = f"plugin file {path.name}"
    before = _registered_by.get(origin, 0)
    _origin_stack.append(origin)
    try:
        spec.loader.exec_module(module)
    except RegistryError:
        del sys.modules[mod_name]
        raise
    except Exception as exc:
        del sys.modules[mod_name]
        raise RegistryError(f"plugin file {path} failed to import: {type(exc).__name__}: {exc}") from exc
    except SystemExit as exc:  # sys.exit() at its top level would end mpsframe without a word
        del sys.modules[mod_name]
        raise RegistryError(f"plugin file {path} called sys.exit({exc.code!r}) at import; a plugin file "
                            "registers stages and sinks, it must not exit") from None
    finally:
        _origin_stack.pop()
    if _registered_by.get(origin, 0) == before:  # listed to no effect: a forgotten @register, say
        del sys.modules[mod_name]
        raise RegistryError(f"plugin file {path} registered no stage or sink: a plugin file registers what it "
                            "defines at import, a stage with @register (mpsframe.stages.registry) and a sink with "
                            "SINKS.register (mpsframe.sinks.registry); see plugins/README.md")
    _loaded_files[path] = module
    return module

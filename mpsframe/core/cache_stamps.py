"""numba cache stamps that cover the mpsframe files a kernel's file imports.

numba keys a cached kernel on its own file's source only.  A kernel that calls a kernel of
another file (compiled into it) or reads another file's constant (frozen into it) kept
the old code after that file changed while its own did not: after a ``git pull`` that
touched ``mpsframe/core/kernels.py`` alone, the cached operators of
``mpsframe/core/operators.py`` would still run the old weights (numba/numba#1833, open;
numba's documentation lists it as a limit of its cache).

:class:`ImportClosureLocator` puts numba's own stamp for the kernel's file next to the
content hashes of every mpsframe module that file imports, directly or through other
mpsframe modules.  Any change there makes numba find the cached kernel stale and compile
it again; a kernel whose file imports nothing of mpsframe keeps numba's own locator.
:func:`install` puts the locator first in numba's list, before any mpsframe kernel is
declared (``mpsframe/core/__init__.py`` calls it).
"""
from __future__ import annotations

import ast
import functools
import hashlib
import os
from pathlib import Path

from numba.core import caching

#: the directory whose modules are tracked: the mpsframe package itself
PACKAGE_ROOT = Path(__file__).resolve().parent.parent
PACKAGE_NAME = PACKAGE_ROOT.name

# numba >= 0.63 dropped the underscores of these names
_CACHE_IMPL = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
_NUMBA_LOCATORS = tuple(_CACHE_IMPL._locator_classes)


def _module_file(module: str) -> Path | None:
    """The source file of mpsframe module ``module`` ("mpsframe.core.kernels"), or None."""
    parts = module.split(".")
    if parts[0] != PACKAGE_NAME:
        return None
    base = PACKAGE_ROOT.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _package_of(path: Path) -> str | None:
    """The dotted package that holds ``path`` (for relative imports), or None outside mpsframe."""
    try:
        relative = path.resolve().parent.relative_to(PACKAGE_ROOT.parent)
    except ValueError:
        return None
    return ".".join(relative.parts)


def _import_statements(source: str):
    """The import statements of ``source`` as parsed nodes, wherever they stand (also in a
    function).  Only lines that begin with ``import`` or ``from`` are parsed, which is
    faster than the whole file; a docstring line that merely looks like one adds a module
    at most."""
    lines = source.splitlines()
    i = 0
    while i < len(lines):
        text = lines[i].strip()
        i += 1
        if not text.startswith(("import ", "from ")):
            continue
        while text.count("(") > text.count(")") and i < len(lines):
            text += " " + lines[i].strip()
            i += 1
        try:
            yield from ast.parse(text.split(";")[0]).body
        except SyntaxError:
            continue


def _imported_modules(path: Path) -> set[str]:
    """Every module named by an import statement anywhere in ``path``, with ``from M import
    N`` giving both M and M.N (N may be a submodule)."""
    modules: set[str] = set()
    for node in _import_statements(path.read_text(encoding="utf-8")):
        if isinstance(node, ast.Import):
            modules.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                package = _package_of(path)
                if package is None:
                    continue
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            modules.add(base)
            modules.update(f"{base}.{alias.name}" for alias in node.names)
    return modules


@functools.lru_cache(maxsize=None)
def _direct_imports(path: Path, st_mtime_ns: int, st_size: int) -> frozenset[Path]:
    del st_mtime_ns, st_size  # the memo's key: a file edited while running is read again
    files = {_module_file(m) for m in _imported_modules(path)}
    return frozenset(f for f in files if f is not None and f != path)


def imported_files(py_file: str | os.PathLike) -> tuple[Path, ...]:
    """The mpsframe source files ``py_file`` imports, directly or through other mpsframe
    modules, sorted; ``py_file`` itself is not among them."""
    start = Path(py_file).resolve()
    seen: set[Path] = set()
    todo = [start]
    while todo:
        path = todo.pop()
        st = path.stat()
        for dependency in _direct_imports(path, st.st_mtime_ns, st.st_size):
            if dependency not in seen and dependency != start:
                seen.add(dependency)
                todo.append(dependency)
    return tuple(sorted(seen))


@functools.lru_cache(maxsize=None)
def _content_hash(path: Path, st_mtime_ns: int, st_size: int) -> str:
    del st_mtime_ns, st_size  # the memo's key, as in _direct_imports
    return hashlib.sha256(path.read_bytes()).hexdigest()


def imports_stamp(files: tuple[Path, ...]) -> tuple[tuple[str, str], ...]:
    """(path relative to the package, sha256 of its bytes) for each file: what a cached kernel
    must match besides its own file."""
    stamp = []
    for path in files:
        try:
            st = path.stat()
            digest = _content_hash(path, st.st_mtime_ns, st.st_size)
        except OSError:  # gone or unreadable: a stamp no cache entry has, so it is compiled again
            digest = "unreadable"
        stamp.append((path.relative_to(PACKAGE_ROOT).as_posix(), digest))
    return tuple(stamp)


class ImportClosureLocator(caching._CacheLocator):
    """numba's locator for a kernel, whose stamp also covers the mpsframe files the kernel's
    file imports (module docstring).  The cache files stay where numba puts them."""

    def __init__(self, inner, imports: tuple[Path, ...]):
        self._inner = inner
        self._imports = imports

    def ensure_cache_path(self):
        self._inner.ensure_cache_path()

    def get_cache_path(self):
        return self._inner.get_cache_path()

    def get_disambiguator(self):
        return self._inner.get_disambiguator()

    def get_source_stamp(self):
        return self._inner.get_source_stamp(), imports_stamp(self._imports)

    @classmethod
    def from_function(cls, py_func, py_file):
        if not os.path.isfile(py_file):
            return None
        try:
            imports = imported_files(py_file)
        except (OSError, UnicodeDecodeError):  # a file it cannot read: numba's own locators decide
            return None
        if not imports:
            return None
        for locator_class in _NUMBA_LOCATORS:
            inner = locator_class.from_function(py_func, py_file)
            if inner is not None:
                return cls(inner, imports)
        return None


def install() -> None:
    """Put :class:`ImportClosureLocator` first in numba's locators (once per process)."""
    if ImportClosureLocator not in _CACHE_IMPL._locator_classes:
        _CACHE_IMPL._locator_classes = [ImportClosureLocator, *_CACHE_IMPL._locator_classes]

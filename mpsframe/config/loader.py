"""Reading a scene file: YAML with line numbers, ``--set`` overrides, and one-paragraph
errors that name the offending key (its YAML path) and, where known, its line."""
from __future__ import annotations

import ast
import math
import operator
from pathlib import Path
from typing import Any, Callable, Iterable

import yaml
from pydantic import BaseModel, ValidationError

from mpsframe.config.files import read_text
from mpsframe.config.hydrograph_file import HydrographFileError, read_hydrograph
from mpsframe.config.key_names import did_you_mean, keys_at, without_tags
from mpsframe.config.models import NAME_PATTERN, Config


class ConfigError(ValueError):
    """A scene file or override is invalid; ``str()`` is the message for the user."""


LineMap = dict[tuple, "int | str"]
"""Key path -> the line it is on in the file, or the ``--set`` item that gave its value."""


class _DuplicateKey(Exception):
    def __init__(self, path: tuple, first: int, again: int):
        self.path, self.first, self.again = path, first, again


def _line_map(node: yaml.Node, path: tuple = (), out: LineMap | None = None) -> LineMap:
    """Key path -> line of ``node``'s keys; raises _DuplicateKey where a mapping names a key
    twice (YAML would keep the last without a word)."""
    out = {} if out is None else out
    out.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key_node, value_node in node.value:
            key = key_node.value
            line = key_node.start_mark.line + 1
            if isinstance(key, str) and key in seen:
                raise _DuplicateKey(path + (key,), seen[key], line)
            seen[key] = line
            out[path + (key,)] = line
            _line_map(value_node, path + (key,), out)
    elif isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            _line_map(item, path + (k,), out)
    return out


def read_yaml(path: Path) -> tuple[dict[str, Any], LineMap]:
    """Parse ``path``; returns the data and a map from key paths to line numbers."""
    path = Path(path)
    text = read_text(path, "config file", lambda message: ConfigError(f"{message}."))
    try:
        loader = yaml.SafeLoader(text)  # one parse for both the data and the lines (yaml.load's steps)
        try:
            node = loader.get_single_node()
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
        lines = _line_map(node) if node is not None else {}
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"{path}: malformed YAML{where}: {problem}.") from None
    except _DuplicateKey as dup:
        key = ".".join(map(str, dup.path))
        raise ConfigError(f"{path}: the key {key} is given twice, at line {dup.first} and at line {dup.again}; "
                          "YAML would keep the second only, so remove one of them.") from None
    except RecursionError:
        raise ConfigError(f"{path}: malformed YAML: its lists or sections nest too deeply to read.") from None
    if data is None:
        raise ConfigError(f"{path} is empty; a scene file needs scene, numerics and run sections.")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the top level must be a mapping (scene:, physics:, numerics:, run:, outputs:), not a {type(data).__name__}.")
    return data, lines


def _names_a_choice(parts: list[str]) -> bool:
    """``numerics.stages.<slot>`` or ``outputs.<k>``: where a bare name stands for
    ``{type: name}`` (mpsframe/config/models.py, NamedChoice)."""
    return (len(parts) == 3 and parts[:2] == ["numerics", "stages"]) or (len(parts) == 2 and parts[0] == "outputs")


def _as_section(node: dict | list, key: str | int, parts: list[str]) -> Any:
    """``node[key]``, for an override to descend into: a stage or sink given by its bare
    name becomes its section ``{type: name}`` first, so that ``--set
    numerics.stages.solver.rtol=1e-4`` works on ``solver: pbicgstab``."""
    if isinstance(node[key], str) and _names_a_choice(parts):
        node[key] = {"type": node[key]}
    return node[key]


def apply_overrides(data: dict[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Apply ``a.b.c=value`` overrides in place; ``value`` is parsed as YAML, list items
    are addressed by index (``outputs.0.every_s=0.1``)."""
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set '{item}' must look like key.path=value (e.g. numerics.l0=0.05).")
        key, raw = item.split("=", 1)
        parts = [p for p in key.strip().split(".")]
        if not all(parts):
            raise ConfigError(f"--set '{item}': the key path '{key}' has an empty part.")
        try:
            value = yaml.safe_load(raw) if raw.strip() else None
        except yaml.YAMLError:
            raise ConfigError(f"--set '{item}': the value '{raw}' is not valid YAML.") from None
        node: Any = data
        for k, part in enumerate(parts):
            last = k == len(parts) - 1
            if isinstance(node, list):
                try:
                    idx = int(part)
                    node[idx]
                except (ValueError, IndexError):
                    raise ConfigError(f"--set '{item}': '{'.'.join(parts[:k])}' is a list; '{part}' is not an index in it.") from None
                if last:
                    node[idx] = value
                else:
                    node = _as_section(node, idx, parts[:k + 1])
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    node.setdefault(part, {})
                    node = _as_section(node, part, parts[:k + 1])
            else:
                raise ConfigError(f"--set '{item}': '{'.'.join(parts[:k])}' is a value, not a section.")
    return data


_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


def _evaluate(expr: str, params: dict[str, float], where: str) -> float:
    """The value of a parameter expression, in floats: numbers, parameter names and
    + - * / ** (a division by zero, an overflow or a complex power named, not raised)."""
    try:
        tree = ast.parse(expr, mode="eval")
    except SyntaxError:
        raise ConfigError(f"invalid config: {where}: '={expr}' is not an arithmetic expression.") from None
    except (RecursionError, MemoryError):
        raise ConfigError(f"invalid config: {where}: '={expr[:40]}...' nests too deeply to read.") from None

    def value(node) -> float:
        if isinstance(node, ast.Expression):
            return value(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id not in params:
                raise ConfigError(f"invalid config: {where}: '={expr}' names '{node.id}', which is not in parameters "
                                  f"({', '.join(sorted(params)) or 'none defined'}).")
            return float(params[node.id])
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](value(node.operand))
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            return _BINARY[type(node.op)](value(node.left), value(node.right))
        raise ConfigError(f"invalid config: {where}: '={expr}' may use only numbers, parameters and + - * / **.")

    try:
        result = value(tree)
    except ZeroDivisionError:
        raise ConfigError(f"invalid config: {where}: '={expr}' divides by zero.") from None
    except OverflowError:
        raise ConfigError(f"invalid config: {where}: '={expr}' is too large for a number.") from None
    except RecursionError:
        raise ConfigError(f"invalid config: {where}: '={expr[:40]}...' nests too deeply.") from None
    if not isinstance(result, float) or not math.isfinite(result):
        raise ConfigError(f"invalid config: {where}: '={expr}' gives {result}, not a finite real number.")
    return result


def substitute_parameters(data: Any, params: dict[str, float], path: tuple = (),
                          locate: Callable[[tuple], str] | None = None) -> Any:
    """Replace every string value '=expr' by its value, using the ``parameters`` section
    (e.g. ``max: [=x_gate + L1, 0.8]``); the expressions allow + - * / ** only.
    ``locate(path)`` names a key in an error (its line in the file)."""
    if isinstance(data, dict):
        return {k: substitute_parameters(v, params, path + (k,), locate) for k, v in data.items()}
    if isinstance(data, list):
        return [substitute_parameters(v, params, path + (i,), locate) for i, v in enumerate(data)]
    if isinstance(data, str) and data.startswith("="):
        where = locate(path) if locate else ".".join(map(str, path))
        return _evaluate(data[1:].strip(), params, where)
    return data


def override_reaches(item: str, dotted: str) -> bool:
    """Whether the ``--set`` item ``item`` (``scene.fluid=[...]``) sets the key ``dotted``
    (``scene.fluid.0.max``), a key above it or one below it."""
    key = item.split("=", 1)[0].strip()
    return any(a == b or a.startswith(b + ".") for a, b in ((dotted, key), (key, dotted)))


def mark_overridden(lines: LineMap, overrides: Iterable[str], flags: dict[str, str] | None = None) -> LineMap:
    """The line map after ``--set`` overrides: each overridden key, and everything under it,
    is attributed to its ``--set`` item instead of to a line of the file it no longer comes from.
    ``flags``: for an override a command-line flag made, the flag as typed (``--end-time -1``)."""
    for item in overrides:
        key = item.split("=", 1)[0].strip()
        path = tuple(int(p) if p.isdigit() else p for p in key.split("."))
        for known in [known for known in lines if known[:len(path)] == path]:
            del lines[known]
        lines[path] = (flags or {}).get(item) or f"--set '{item}'"
    return lines


def format_location(loc: tuple, lines: LineMap, source: str) -> str:
    """'numerics.solver.rtol (config.yaml, line 12)' for a pydantic error location,
    'numerics.l0 (from --set 'numerics.l0=abc')' where an override gave the value, or
    'scene.solids.0 (c.yaml, line 10; with --set 'scene.solids.0.max=[1, 1]')' where an
    override gave a key under the section a check refused."""
    clean = tuple(p for p in loc if not (isinstance(p, str) and ("[" in p or p in {"function-after", "function-before"})))
    dotted = ".".join(str(p) for p in clean) or "(top level)"
    line = None
    for k in range(len(clean), -1, -1):
        if clean[:k] in lines:
            line = lines[clean[:k]]
            break
    if isinstance(line, str):
        return f"{dotted} (from {line})"
    # a check of a whole section (a solid's min below its max) may fail on a key under it
    # that an override gave: name that override too, so the file is not blamed alone
    under = [given for key, given in lines.items()
             if isinstance(given, str) and len(key) > len(clean) and key[:len(clean)] == clean]
    also = "".join(f"; with {given}" for given in under)
    return f"{dotted} ({source}, line {line}{also})" if line else f"{dotted} ({source}{also})"


def explain_validation_error(err: ValidationError, lines: LineMap, source: str, prefix: tuple = (),
                             model: type[BaseModel] | None = None) -> str:
    """One paragraph naming each offending key (its YAML path and line). ``model``: the
    model ``err`` came from, so that an unknown key gets the closest valid one."""
    parts = []
    for e in err.errors()[:5]:
        loc = prefix + (without_tags(model, tuple(e["loc"])) if model else tuple(e["loc"]))
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            hint = did_you_mean(e["loc"][-1], keys_at(model, tuple(e["loc"])[:-1])) if model else ""
            msg = f"unknown key;{hint} (`mpsframe schema` lists the valid keys)" if hint else \
                "unknown key (check its spelling; `mpsframe schema` lists the valid keys)"
        elif e["type"] == "missing":
            msg = "required key is missing"
        elif e["type"] == "string_pattern_mismatch" and e.get("ctx", {}).get("pattern") == NAME_PATTERN:
            msg = (f"{e['input']!r} may hold only letters, digits, '_', '-' and '.' (names head CSV columns, "
                   "label ROS 2 arrays and name files and run directories)")
        elif msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        parts.append(f"{format_location(loc, lines, source)}: {msg}")
    more = len(err.errors()) - 5
    tail = f" (and {more} more)" if more > 0 else ""
    return "invalid config: " + "; ".join(parts) + tail + "."


def typed_files_from_here(data: dict[str, Any], overrides: Iterable[str]) -> None:
    """Make the relative file names a ``--set`` of ``overrides`` gave (a plugin, an
    inflow's hydrograph) absolute from the current directory, as every file named on the
    command line is (``--out``, a run directory); the scene file's own names stay
    relative to it.  A resumed run's scene file is its run directory's
    config.resolved.yaml, beside which no one keeps a new forecast."""
    def here(name: Any) -> Any:
        return str(Path.cwd() / name) if isinstance(name, str) and not Path(name).is_absolute() else name

    def typed(dotted: str) -> bool:
        return any(override_reaches(item, dotted) for item in overrides)

    if isinstance(data.get("plugins"), list):
        data["plugins"] = [here(f) if typed(f"plugins.{k}") else f for k, f in enumerate(data["plugins"])]
    scene = data.get("scene")
    inflows = scene.get("inflows") if isinstance(scene, dict) else None
    for k, inflow in enumerate(inflows if isinstance(inflows, list) else []):
        if isinstance(inflow, dict) and typed(f"scene.inflows.{k}.discharge"):
            inflow["discharge"] = here(inflow.get("discharge"))


def inline_hydrograph_files(data: dict[str, Any], base_dir: Path, lines: LineMap, source: str) -> None:
    """Put the rows of every inflow ``discharge`` given as a file name (relative to
    ``base_dir``, the scene file's folder) in place of the name
    (mpsframe/config/hydrograph_file.py)."""
    scene = data.get("scene")
    inflows = scene.get("inflows") if isinstance(scene, dict) else None
    for k, inflow in enumerate(inflows if isinstance(inflows, list) else []):
        if isinstance(inflow, dict) and isinstance(inflow.get("discharge"), str):
            try:
                inflow["discharge"] = read_hydrograph(base_dir / inflow["discharge"])
            except HydrographFileError as exc:
                where = format_location(("scene", "inflows", k, "discharge"), lines, source)
                raise ConfigError(f"invalid config: {where}: {exc}.") from None


def load_config(path: Path, overrides: Iterable[str] = (),
                flags: dict[str, str] | None = None) -> tuple[Config, dict[str, Any], LineMap]:
    """Read, override and validate a scene file (phase 1; stages are checked later).

    Returns the model, the raw data after overrides, and the line map.  ``flags``: see
    :func:`mark_overridden`.
    """
    data, lines = read_yaml(Path(path))
    overrides = list(overrides)
    apply_overrides(data, overrides)
    mark_overridden(lines, overrides, flags)
    params = data.get("parameters") or {}
    if not isinstance(params, dict) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in params.values()):
        raise ConfigError(f"invalid config: {format_location(('parameters',), lines, Path(path).name)}: must map names to numbers.")

    def locate(key: tuple) -> str:
        return format_location(key, lines, Path(path).name)

    data = {k: (v if k == "parameters" else substitute_parameters(v, params, (k,), locate)) for k, v in data.items()}
    typed_files_from_here(data, overrides)
    inline_hydrograph_files(data, Path(path).resolve().parent, lines, Path(path).name)
    try:
        cfg = Config.model_validate(data)
    except ValidationError as err:
        raise ConfigError(explain_validation_error(err, lines, Path(path).name, model=Config)) from None
    return cfg, data, lines

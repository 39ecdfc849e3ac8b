"""The JSON schema of a scene file (``mpsframe schema``), for editors that complete and
check YAML against one.

It is the pydantic schema of :class:`~mpsframe.config.models.Config` with one change: a
number may also be written as a parameter expression, a string ``'=a + b'``, since the
loader evaluates those before validation (config/loader.py ``substitute_parameters``).
Without it an editor marked every expression of the shipped configs as an error.
"""
from __future__ import annotations

from typing import Any

from mpsframe.config.models import Config

EXPRESSION = {
    "type": "string",
    "pattern": "^=",
    "description": "a parameter expression, '=name' or '=a + b * 2' (+ - * / ** of numbers and parameters)",
}


def scene_file_schema() -> dict[str, Any]:
    """The schema of a scene file, numbers open to parameter expressions."""
    return _open_numbers(Config.model_json_schema())


def _open_numbers(node: Any) -> Any:
    """``node`` with each ``{"type": "number" | "integer", ...}`` turned into
    ``{"anyOf": [that, EXPRESSION]}`` (its description and default kept outside)."""
    if isinstance(node, list):
        return [_open_numbers(item) for item in node]
    if not isinstance(node, dict):
        return node
    node = {key: (value if key in ("default", "examples", "const", "enum") else _open_numbers(value))
            for key, value in node.items()}
    if node.get("type") in ("number", "integer"):
        outer = {k: node.pop(k) for k in ("title", "description", "default") if k in node}
        return {**outer, "anyOf": [node, EXPRESSION]}
    return node

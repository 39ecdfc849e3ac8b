"""The keys a section of a scene file takes, for the "did you mean" of an unknown key.

A misspelled key (``run.end_tim``, ``fill: volum`` under a fluid box's ``fil``) is
refused by the strict models; these helpers find the keys valid at the same place, by
walking the pydantic model along the error's location, and the closest of them.
"""
from __future__ import annotations

import difflib
import types
import typing
from typing import Any

from pydantic import BaseModel


def _members(annotation: Any) -> list[Any]:
    """The alternatives of an annotation: the members of a union (``X | None``, a
    discriminated union of solids), the annotation itself otherwise; ``Annotated`` unwrapped."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _members(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        return [m for arg in typing.get_args(annotation) for m in _members(arg)]
    return [annotation]


def _below(annotations: list[Any], part: str | int) -> list[Any]:
    """The annotations one location part below ``annotations``: a list's items for an
    index, a model's field for its name; empty where no member knows the part."""
    below: list[Any] = []
    for annotation in annotations:
        origin = typing.get_origin(annotation)
        if isinstance(part, int) and origin in (list, tuple):
            below += [m for arg in typing.get_args(annotation)[:1] for m in _members(arg)]
        elif isinstance(annotation, type) and issubclass(annotation, BaseModel) and part in annotation.model_fields:
            below += _members(annotation.model_fields[part].annotation)
    return below


def _tagged(annotations: list[Any], part: str | int) -> list[Any]:
    """The member of a discriminated union that ``part`` tags, where pydantic put the tag
    into the location (the solid's ``type`` in ``scene.solids.0.box.min``); empty where
    ``part`` is no tag."""
    if not isinstance(part, str):
        return []
    models = [a for a in annotations if isinstance(a, type) and issubclass(a, BaseModel)]
    if len(models) < 2 or _below(annotations, part):
        return []
    return [m for m in models
            if any(typing.get_origin(f.annotation) is typing.Literal and part in typing.get_args(f.annotation)
                   for f in m.model_fields.values())]


def without_tags(model: type[BaseModel], loc: tuple) -> tuple:
    """``loc`` as the file spells it: ``scene.solids.0.min`` for pydantic's
    ``scene.solids.0.box.min``."""
    annotations: list[Any] = [model]
    kept = []
    for part in loc:
        member = _tagged(annotations, part)
        if member:
            annotations = member
            continue
        kept.append(part)
        annotations = _below(annotations, part) or annotations
    return tuple(kept)


def keys_at(model: type[BaseModel], loc: tuple) -> list[str]:
    """The keys the section at ``loc`` (a pydantic error location without the key
    itself, tags included or not) takes, from ``model`` down; empty where the walk
    finds no model."""
    annotations: list[Any] = [model]
    for part in loc:
        annotations = _tagged(annotations, part) or _below(annotations, part) or annotations
    names: list[str] = []
    for annotation in annotations:
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            names += [n for n in annotation.model_fields if n not in names]
    return names


def closest(name: str, candidates: list[str]) -> str | None:
    """The candidate ``name`` was most likely meant to be, or None where none is close."""
    found = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    return found[0] if found else None


def did_you_mean(name: Any, candidates: list[str]) -> str:
    """`` did you mean 'end_time'?`` for a misspelled key, or "" where no key is close."""
    match = closest(str(name), candidates)
    return f" did you mean '{match}'?" if match else ""

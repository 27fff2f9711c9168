"""Pydantic's errors on a scenario as messages a user can act on: the key's path as the
user wrote it, the line, what was wrong, and (for a misspelt key) the key meant.

The models are :mod:`asvtraj.scenario.schema`; ``_model_at`` walks their tree to find a key's
model, so its allowed keys and a suggestion can be named.
"""

from __future__ import annotations

import difflib
import types
import typing
from typing import Annotated, Any

from pydantic import BaseModel, ValidationError

from asvtraj.scenario.safe_yaml import key_path
from asvtraj.scenario.schema import (
    OBSTACLE_TYPES,
    CuboidSpec,
    CylinderSpec,
    LatLonSpec,
    PolygonSpec,
    ScenarioSpec,
)

_UNION_TAGS = {"cuboid": CuboidSpec, "cylinder": CylinderSpec, "polygon": PolygonSpec}


def _model_at(loc: tuple[str | int, ...]) -> type[BaseModel] | None:
    """The schema model that owns the mapping at ``loc`` (for "did you mean" suggestions)."""
    current: Any = ScenarioSpec
    for part in loc:
        if part == "LatLonSpec":  # the {lat, lon} branch of a position
            current = LatLonSpec
            continue
        if isinstance(current, type) and issubclass(current, BaseModel):
            if part == current.__name__ and part not in current.model_fields:
                continue  # pydantic's name for the branch of a union (`str | VesselSpec`)
            if isinstance(part, str) and part in _UNION_TAGS and part not in current.model_fields:
                current = _UNION_TAGS[part]
                continue
            if not isinstance(part, str) or part not in current.model_fields:
                return None
            current = current.model_fields[part].annotation
        elif isinstance(part, str) and part in _UNION_TAGS:
            current = _UNION_TAGS[part]
            continue
        current = _unwrap(current, index=isinstance(part, int))
    current = _unwrap(current, index=False)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _unwrap(tp: Any, index: bool) -> Any:
    """Strip Optional / Annotated / unions down to one model class; step into tuples."""
    for _ in range(8):
        origin = typing.get_origin(tp)
        if origin is Annotated:
            tp = typing.get_args(tp)[0]
        elif origin in (typing.Union, types.UnionType):
            models = [a for a in typing.get_args(tp)
                      if isinstance(a, type) and issubclass(a, BaseModel)]
            others = [a for a in typing.get_args(tp) if a is not type(None)]
            tp = models[0] if len(models) == 1 else (others[0] if len(others) == 1 else tp)
            if not models and len(others) != 1:
                return tp
        elif origin is tuple and index:
            tp = typing.get_args(tp)[0]
            index = False
        else:
            return tp
    return tp


def _display_loc(loc: tuple[str | int, ...], data: Any) -> tuple[str | int, ...]:
    """The error location as the user wrote it: drop pydantic's union-tag steps."""
    out: list[str | int] = []
    current = data
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(current, dict):
            if part in current:
                out.append(part)
                current = current[part]
            elif last or part not in _UNION_TAGS:
                out.append(part)
                current = None
            continue
        if isinstance(current, tuple) and isinstance(part, int) and part < len(current):
            out.append(part)
            current = current[part]
            continue
        if part in _UNION_TAGS and not last:
            continue
        out.append(part)
        current = None
    return tuple(out)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def value_kind(value: Any) -> str:
    return {dict: "a mapping", tuple: "a list", str: "text", bool: "true/false",
            type(None): "nothing (null)", int: "a number", float: "a number"}.get(
                type(value), type(value).__name__)


# Words people use for a key we spell otherwise (the unit is in our names).
_SYNONYMS = {"heading": "heading_deg", "yaw": "heading_deg", "psi": "heading_deg",
             "theta": "heading_deg", "heading_rad": "heading_deg", "yaw_rad": "yaw_deg",
             "angle": "yaw_deg", "rotation": "yaw_deg", "r": "radius", "size_m": "size",
             "latitude": "lat", "longitude": "lon", "lng": "lon", "long": "lon"}


def suggestion(name: str, allowed: list[str]) -> str | None:
    """The allowed key ``name`` most likely meant: itself with its unit (``yaw`` ->
    ``yaw_deg``), a known synonym, else the closest spelling."""
    for candidate in (f"{name}_deg", _SYNONYMS.get(name)):
        if candidate in allowed:
            return candidate
    close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.5)
    return close[0] if close else None


def _message(err: dict[str, Any], loc: tuple[str | int, ...]) -> str:
    kind, value, ctx = err["type"], err.get("input"), err.get("ctx") or {}
    name = loc[-1] if loc else ""
    if kind == "extra_forbidden":
        model = _model_at(tuple(err["loc"])[:-1])
        allowed = list(model.model_fields) if model else []
        if "type" in allowed:
            allowed.remove("type")  # the tag is there already
        parent = key_path(loc[:-1]) or "the top level"
        close = suggestion(str(name), allowed)
        hint = f"; did you mean {close!r}?" if close else ""
        listing = f" (allowed: {', '.join(allowed)})" if allowed else ""
        return f"unknown key {name!r} in {parent}{hint}{listing}"
    if kind == "missing":
        return f"missing required key {name!r}"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        got = f"unknown obstacle type {_show(value.get('type'))}" if isinstance(value, dict) \
            and "type" in value else "obstacle has no 'type'"
        return f"{got}; use one of: {', '.join(OBSTACLE_TYPES)}"
    if kind == "finite_number":
        return f"must be a finite number, got {_show(value)}"
    if kind in ("float_type", "int_type", "float_parsing", "int_parsing"):
        want = "a whole number" if kind.startswith("int") else "a number"
        return f"expected {want}, got {value_kind(value)} {_show(value)}"
    if kind == "int_from_float":
        return f"expected a whole number, got {_show(value)}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[kind]
        bound = next(iter(ctx.values()))
        return f"must be {op} {bound:g}, got {_show(value)}"
    if kind == "tuple_type":
        return f"expected a list, got {value_kind(value)} {_show(value)}"
    if kind in ("too_short", "too_long"):
        count = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        return f"expected {count} values, got {ctx.get('actual_length', '?')}: {_show(value)}"
    if kind == "string_pattern_mismatch":
        return f"{_show(value)} must use only lower-case letters, digits, '_' and '-'"
    if kind == "string_type":
        return f"expected text, got {value_kind(value)} {_show(value)}"
    if kind == "literal_error":
        return f"{_show(value)} is not allowed; use one of: {ctx.get('expected', '')}"
    if kind == "model_type" or kind == "model_attributes_type" or kind == "dict_type":
        return f"expected a mapping of keys, got {value_kind(value)} {_show(value)}"
    return str(err["msg"])


def schema_errors(exc: ValidationError, data: Any) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    seen: set[tuple[str, str]] = set()
    errors = exc.errors()
    # `vessel` is `str | mapping`: report the branch the user chose, not both.
    for err in errors:
        loc = tuple(err["loc"])
        given = err.get("input")
        if err["type"] == "too_short" and isinstance(given, (tuple, list)) and \
                len(given) >= (err.get("ctx") or {}).get("min_length", 0):
            continue  # pydantic counts only the valid items: an item's error says it already
        if loc and loc[0] == "vessel" and len(loc) > 1:
            branch_is_str = loc[1] == "str"
            if branch_is_str != isinstance(data.get("vessel"), str):
                continue
            loc = ("vessel", *loc[2:])
        chosen = _chosen_branch(loc, data)
        if chosen is None:
            continue
        loc = _display_loc(chosen, data)
        key = key_path(loc)
        text = _message({**err, "loc": tuple(err["loc"])}, loc)
        if (key, text) not in seen:
            seen.add((key, text))
            out.append((key, text))
    return _merge_misspelt(out)


def _chosen_branch(loc: tuple[str | int, ...], data: Any) -> tuple[str | int, ...] | None:
    """A position is ``[x, y]`` or ``{lat, lon}``: report only the branch the user wrote
    (None: this error is the other branch's), without pydantic's branch name in the key."""
    for i, part in enumerate(loc):
        if part == "LatLonSpec" or (isinstance(part, str) and part.startswith("tuple[")):
            value: Any = data
            for step in loc[:i]:
                if step in _UNION_TAGS and isinstance(value, dict) and step not in value:
                    continue  # pydantic's step into an obstacle type, not the user's key
                try:
                    value = value[step]
                except (KeyError, IndexError, TypeError):
                    value = None
                    break
            if (part == "LatLonSpec") != isinstance(value, dict):
                return None
            return loc[:i] + loc[i + 1:]
    return loc


def _merge_misspelt(found: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """``raduis: 2`` is one mistake, not two: a missing key that an unknown key beside it
    was meant to be is reported only as the unknown key (with its suggestion)."""
    meant = set()
    for key, text in found:
        if text.startswith("unknown key") and "did you mean" in text:
            parent = key.rpartition(".")[0]
            meant.add((parent, text.split("did you mean ")[1].split("?")[0].strip("'")))
    return [(key, text) for key, text in found
            if not (text.startswith("missing required key") and
                    (key.rpartition(".")[0], key.rpartition(".")[2]) in meant)]


"""The scenario reference, written from the schema so that it cannot drift from what the
loader accepts: every key's path, type, default, allowed values and description
(:mod:`asvtraj.scenario.schema`, where the descriptions live), and the vessel presets with
what their ``null`` defaults come to (:mod:`asvtraj.scenario.vessel`, :mod:`.records`).

    python -m asvtraj.scenario.schema_doc                           # print the tables
    python -m asvtraj.scenario.schema_doc --write docs/scenario.md  # refresh them in place
    python -m asvtraj.scenario.schema_doc --check docs/scenario.md  # exit 1 if stale

In the Markdown file each table sits between ``<!-- generated: NAME -->`` and
``<!-- end generated: NAME -->``; the text around the markers is the author's.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import types
import typing
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from asvtraj.scenario.records import ColregsSettings, OptimizerSettings
from asvtraj.scenario.schema import MAX_MAGNITUDE, AngleDeg, LatLonSpec, ScenarioSpec
from asvtraj.scenario.vessel import PRESETS

_NONE = type(None)


def _strip_meta(tp: Any) -> list[Any]:
    """The constraints an ``Annotated`` alias carries (``Field(ge=...)`` unpacked)."""
    out: list[Any] = []
    for m in typing.get_args(tp)[1:]:
        out.extend(m.metadata if isinstance(m, FieldInfo) else [m])
    return out

# Bounds every number has (the schema's sanity limits), said once above the table, not per row:
# magnitudes up to MAX_MAGNITUDE, angles within +-_ANGLE_LIMIT degrees.
_ANGLE_LIMIT = max(float(getattr(m, "le", None) or 0.0) for m in _strip_meta(AngleDeg))
# Keys whose values the schema types as text but the loader checks against a table.
_ALLOWED_BY_LOADER = {"vessel": tuple(PRESETS), "vessel.preset": tuple(PRESETS)}


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _strip(tp: Any) -> tuple[Any, list[Any]]:
    """``tp`` without ``Annotated``, and the metadata it carried."""
    meta: list[Any] = []
    while typing.get_origin(tp) is Annotated:
        tp, *more = typing.get_args(tp)
        for m in more:
            meta.extend(m.metadata if isinstance(m, FieldInfo) else [m])
    return tp, meta


def _members(tp: Any) -> list[Any]:
    """The alternatives of a union (``None`` dropped), else ``[tp]``."""
    tp, _ = _strip(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return [a for a in typing.get_args(tp) if a is not _NONE]
    return [tp]


def _nullable(tp: Any) -> bool:
    tp, _ = _strip(tp)
    return typing.get_origin(tp) in (typing.Union, types.UnionType) and \
        _NONE in typing.get_args(tp)


def _type(tp: Any) -> str:
    """How a YAML writer sees ``tp``: number, [number, number], list of mappings, ..."""
    tp, _ = _strip(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        names = list(dict.fromkeys(_type(a) for a in _members(tp)))
        return " or ".join(names + (["null"] if _nullable(tp) else []))
    if typing.get_origin(tp) is Literal:
        return "text"
    if typing.get_origin(tp) is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            item = _type(args[0])
            return f"list of {'mappings' if item == 'mapping' else item}"
        return "[" + ", ".join(_type(a) for a in args) + "]"
    if tp is LatLonSpec:
        return "{lat, lon}"
    if _is_model(tp):
        return "mapping"
    return {float: "number", int: "whole number", bool: "true or false", str: "text"}.get(
        tp, getattr(tp, "__name__", str(tp)))


def _number(value: float) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _bounds(meta: list[Any], text: bool = False) -> str:
    """``0 to 0.9``, ``> 0``, ``1 to 100 characters`` ... ('' for the generic bounds)."""
    found = {a: getattr(m, a) for m in meta
             for a in ("ge", "gt", "le", "lt", "min_length", "max_length", "pattern")
             if getattr(m, a, None) is not None}
    low = found.get("ge", found.get("gt"))
    high = found.get("le", found.get("lt"))
    if low is not None and high is not None and -float(low) == float(high) == _ANGLE_LIMIT:
        low = high = None  # any angle
    if low is not None and abs(float(low)) >= MAX_MAGNITUDE:
        low = None
    if high is not None and abs(float(high)) >= MAX_MAGNITUDE:
        high = None  # no bound a user would meet
    parts = []
    if low is not None and high is not None and "ge" in found and "le" in found:
        parts.append(f"{_number(low)} to {_number(high)}")
    else:
        if low is not None:
            parts.append(f"{'>=' if 'ge' in found else '>'} {_number(low)}")
        if high is not None:
            parts.append(f"{'<=' if 'le' in found else '<'} {_number(high)}")
    if "min_length" in found or "max_length" in found:
        unit = "characters" if text else "items"
        least, most = found.get("min_length"), found.get("max_length")
        if least == 1 and most is None:
            parts.append("not empty")
        else:
                parts.append(f"{least} to {most} {unit}" if least is not None and most is not None
                         else f"at least {least} {unit}" if least is not None
                         else f"at most {most} {unit}")
    if "pattern" in found:
        parts.append(f"`{found['pattern']}`")
    return ", ".join(parts)


def _allowed(path: str, info: FieldInfo) -> str:
    """Allowed values or range of one key, from its type's literals and constraints."""
    if path in _ALLOWED_BY_LOADER:
        return ", ".join(f"`{v}`" for v in _ALLOWED_BY_LOADER[path])
    out = []
    for member in _members(_strip(info.annotation)[0]) if info.annotation else []:
        base, meta = _strip(member)
        if typing.get_origin(base) is Literal:
            out.append(", ".join(f"`{v}`" for v in typing.get_args(base)))
        elif typing.get_origin(base) is tuple:
            args = typing.get_args(base)
            items = [_bounds(_strip(a)[1]) for a in args if a is not Ellipsis]
            own = _bounds(meta)
            if own:
                out.append(own)
            if items and items[0] and len(set(items)) == 1:
                out.append(f"each {items[0]}")
        else:
            bound = _bounds(meta, text=base is str)
            if bound:
                out.append(bound)
    own = _bounds(info.metadata, text=_strip(info.annotation)[0] is str)
    return "; ".join(dict.fromkeys(x for x in [*out, own] if x))


def _yaml(value: Any) -> str:
    """A default as it would be written in the YAML file."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, float):
        return _number(value)
    return str(value)


def _default(info: FieldInfo) -> str:
    if info.is_required():
        return "required"
    if isinstance(info.default, BaseModel):
        return "(below)"
    return f"`{_yaml(info.default)}`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _nested(tp: Any) -> list[tuple[str, type[BaseModel]]]:
    """The models a key's value may hold, with the path step into them: ``("", Model)`` for a
    mapping, ``("[]", Model)`` for a list of them (a union lists each member)."""
    out: list[tuple[str, type[BaseModel]]] = []
    for member in _members(tp):
        base, _ = _strip(member)
        if _is_model(base) and base is not LatLonSpec:
            out.append(("", base))
        elif typing.get_origin(base) is tuple:
            args = typing.get_args(base)
            if len(args) == 2 and args[1] is Ellipsis:
                out.extend(("[]", m) for step, m in _nested(args[0]) if step == "")
    return out


def _rows(model: type[BaseModel], prefix: str = "") -> Iterator[tuple[str, ...]]:
    for name, info in model.model_fields.items():
        if name == "type" and typing.get_origin(_strip(info.annotation)[0]) is Literal:
            continue  # the obstacle's tag: its own row says it
        path = f"{prefix}{name}"
        yield (f"`{path}`", _cell(_type(info.annotation)), _cell(_default(info)),
               _cell(_allowed(path, info)), _cell(info.description or ""))
        inner = _nested(info.annotation)
        for step, sub in inner:
            tag = sub.model_fields.get("type")
            if tag is not None and typing.get_origin(_strip(tag.annotation)[0]) is Literal:
                shape = typing.get_args(_strip(tag.annotation)[0])[0]
                yield (f"`{path}{step}` with `type: {shape}`", "mapping", "", "",
                       _cell(typing.cast(str, sub.__doc__).strip()))
            yield from _rows(sub, f"{path}{step}.")


def keys_table() -> str:
    """Every key a scenario file may hold, in the order of the schema."""
    head = ("| key | type | default | allowed | meaning |\n"
            "|---|---|---|---|---|\n")
    return head + "".join("| " + " | ".join(row) + " |\n" for row in _rows(ScenarioSpec))


def presets_table() -> str:
    """The vessel presets' numbers, and what the ``null`` defaults that depend on the vessel
    (``optimizer.cruise_speed``) come to for each, and the least an auto ship domain keeps
    (``colregs.safety_distance``)."""
    optimizer, colregs = OptimizerSettings(), ColregsSettings()
    head = ("| preset | mass kg | Iz kg m^2 | damping Xu, Yv, Nr | quadratic X_u\\|u\\|, "
            "Y_v\\|v\\|, N_r\\|r\\| | b m | hull m | thrust per thruster N | draught m | "
            "full thrust holds | cruise_speed: null | safety_distance: auto, at least |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    rows = []
    for name, v in PRESETS.items():
        rows.append(
            f"| `{name}` | {v.mass:g} | {v.inertia_z:g} | "
            f"{', '.join(f'{d:g}' for d in v.damping)} | "
            f"{', '.join(f'{d:g}' for d in v.quadratic_damping)} | {v.half_beam_b:g} | "
            f"{v.length:g} x {v.width:g} | {v.thrust_min:g} to +{v.thrust_max:g} | "
            f"{v.draught:g} | {v.steady_surge_max:.2f} m/s, "
            f"{math.degrees(v.steady_yaw_rate_max):.1f} deg/s | "
            f"{optimizer.cruise(v):.2f} m/s | {colregs.distance(v.length):.2f} m |\n")
    return head + "".join(rows)


def keys_note() -> str:
    """The bounds every number has, said once."""
    return (f"Every number is finite and within +-{MAX_MAGNITUDE:,.0f} (an angle within "
            f"+-{_ANGLE_LIMIT:,.0f} deg) unless the table narrows it.\n")


BLOCKS: dict[str, Callable[[], str]] = {
    "presets": presets_table, "keys": lambda: keys_note() + "\n" + keys_table()}


def _marker(name: str) -> tuple[str, str]:
    return (f"<!-- generated: {name} (python -m asvtraj.scenario.schema_doc --write) -->\n",
            f"<!-- end generated: {name} -->")


def fill(text: str) -> str:
    """``text`` with every generated block written afresh (KeyError: a block is missing)."""
    for name, make in BLOCKS.items():
        begin, end = _marker(name)
        pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), flags=re.S)
        if not pattern.search(text):
            raise KeyError(f"no block {name!r}: put {begin.strip()} ... {end} in the file")
        block = begin + make() + end
        text = pattern.sub(lambda _m: block, text, count=1)  # noqa: B023 - called right here
    return text


def schema_defaults(model: type[BaseModel] = ScenarioSpec, prefix: str = "") -> dict[str, Any]:
    """Every key that has a default, by its dotted path, as YAML would read it (lists for
    tuples), descending into the settings mappings (``limits.surge``: [-0.1, 1.7], ...)."""
    out: dict[str, Any] = {}
    for name, info in model.model_fields.items():
        if info.is_required():
            continue
        if isinstance(info.default, BaseModel):
            out.update(schema_defaults(type(info.default), f"{prefix}{name}."))
        else:
            out[f"{prefix}{name}"] = _plain(info.default)
    return out


def _plain(value: Any) -> Any:
    return [_plain(v) for v in value] if isinstance(value, tuple | list) else value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m asvtraj.scenario.schema_doc",
                                     description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", metavar="FILE.md", type=Path,
                       help="rewrite the generated blocks of FILE.md in place")
    group.add_argument("--check", metavar="FILE.md", type=Path,
                       help="exit 1 if FILE.md's generated blocks are stale")
    args = parser.parse_args(argv)
    if args.write is None and args.check is None:
        for name, make in BLOCKS.items():
            print(f"{_marker(name)[0]}{make()}{_marker(name)[1]}\n")
        return 0
    path = args.write or args.check
    text = path.read_text(encoding="utf-8")
    fresh = fill(text)
    if args.check is not None:
        if fresh != text:
            print(f"{path}: stale; run python -m asvtraj.scenario.schema_doc --write {path}",
                  file=sys.stderr)
            return 1
        return 0
    path.write_text(fresh, encoding="utf-8")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

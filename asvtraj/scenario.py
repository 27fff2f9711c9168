"""Scenario files: strict YAML in, frozen dataclasses out.

Reading happens in three layers, each refusing what it cannot vouch for:

1. **YAML** (:func:`_read_yaml`): PyYAML's *safe* composer builds the node tree; we convert it
   ourselves, so only plain tags (mapping, sequence, string, number, bool, null) are accepted
   and ``!!python/object`` and friends are refused by name. Duplicate keys are errors (plain
   PyYAML keeps the last one silently), an alias bomb is measured before it is expanded, and
   every key's line is remembered for the messages. ``1e3`` is a number here (YAML 1.2), not
   the string PyYAML 1.1 makes of it.
2. **Schema** (the ``*Spec`` pydantic models): exactly the keys of ``CONTRACT.md`` plus our
   documented extensions, strict types, finite numbers, positive sizes. Unknown keys are
   refused with a suggestion.
3. **Meaning** (:func:`_build`): degrees become radians here and nowhere else, presets are
   applied, and cross-field rules (area min < max, start inside the area, one corridor per
   segment) are checked.

Geometric checks that need the collision world (is the start's hull clear of obstacle 2?)
are done by :func:`asvtraj.world.check_endpoints`, which raises the same :class:`ScenarioError`.

Terms: a *waypoint* is a point the trajectory must pass; a *segment* is the part of the
trajectory between two consecutive points of start, waypoints..., goal; a *corridor* is the box
the centre of the vessel must stay in during one segment.
"""

from __future__ import annotations

import difflib
import math
import re
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from asvtraj.errors import Problem, ScenarioError
from asvtraj.geometry import Box, Cuboid, Cylinder, Obstacle
from asvtraj.vessel import OVERRIDABLE, PRESETS, Vessel, vessel_from

# Anything bigger than this (m, s, N ...) is a typo, not a harbour: 1e308 would overflow
# areas, and RRT* sampling a 1e12 m square is not a plan anyone wants.
MAX_MAGNITUDE = 1.0e6
MAX_FILE_BYTES = 20_000_000
MAX_YAML_VALUES = 1_000_000  # after expanding aliases; a billion-laughs file is refused
NAME_PATTERN = r"^[a-z0-9_-]+$"

OBJECTIVES = ("min_control", "min_acceleration")

# --------------------------------------------------------------------------------------------
# Result types
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Pose:
    """Position (m) and heading (rad, anticlockwise from +x) of the vessel's centre."""

    x: float
    y: float
    heading: float

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Limits:
    """Bounds on the body velocities (and optional accelerations) and on the segment time T.

    ``yaw_rate`` and ``yaw_accel`` are in rad/s and rad/s^2 (``_deg`` in the file).
    """

    surge: tuple[float, float] = (-0.1, 1.7)
    sway: tuple[float, float] = (-1.0, 1.0)
    yaw_rate: tuple[float, float] = (-math.pi / 6.0, math.pi / 6.0)
    segment_time_max: float = 35.0
    surge_accel: tuple[float, float] | None = None
    sway_accel: tuple[float, float] | None = None
    yaw_accel: tuple[float, float] | None = None


@dataclass(frozen=True)
class PlannerSettings:
    """RRT* front-end settings (``planner:``)."""

    seed: int = 0
    iterations: int = 2000
    step: float | None = None  # m; None: a tenth of the area's diagonal
    goal_bias: float = 0.05
    variant: str = "rrtstar"
    time_budget_s: float | None = None
    margin: float = 0.0  # m of clearance beyond the hull's circumscribed radius
    rewire_factor: float = 2.0  # gamma over its theoretical lower bound (asvtraj.rrtstar)


@dataclass(frozen=True)
class OptimizerSettings:
    """Back-end settings (``optimizer:``). ``None`` weights mean the calibrated defaults."""

    mode: str = "sequential"
    model: str = "fossen"
    intervals: int = 40
    lambda_control: float | None = None
    lambda_acceleration: float | None = None


@dataclass(frozen=True)
class Environment:
    """Disturbances for the simulator (``environment:``), in the earth frame.

    ``current``: the water's velocity over ground (m/s), as (east, north); Fossen (2011,
    Sec. 10.3) models it through the velocity relative to the water. ``wind``: a constant force
    on the hull (N), as (east, north).
    """

    current: tuple[float, float] = (0.0, 0.0)
    wind: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class SimulationSettings:
    """The model `asvtraj simulate` sails the plan on (``simulation:``); see
    :mod:`asvtraj.simulate` for the sources of the defaults."""

    model: str = "rich"  # rich | planner
    added_mass: tuple[float, float, float] = (5.0, 5.0, 1.0)  # X_udot, Y_vdot, N_rdot
    quadratic_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)  # X_u|u|, Y_v|v|, N_r|r|
    thruster_time_constant: float = 0.05  # s
    dt: float = 0.01  # s, the controller's period and the integrator's step
    settle_s: float = 0.0  # s simulated after the plan's end (thrusters off)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Angles are radians; everything is SI."""

    name: str
    area: Box
    vessel: Vessel
    start: Pose
    goal: Pose
    obstacles: tuple[Obstacle, ...] = ()
    limits: Limits = Limits()
    planner: PlannerSettings = PlannerSettings()
    optimizer: OptimizerSettings = OptimizerSettings()
    objective: str = "min_control"
    waypoints: tuple[tuple[float, float], ...] | None = None
    corridors: tuple[Box, ...] | None = None
    environment: Environment = Environment()
    simulation: SimulationSettings = SimulationSettings()
    source: str = "<memory>"
    lines: Mapping[str, int] = field(default_factory=dict, compare=False, repr=False)

    def line_of(self, key: str) -> int | None:
        """Line of ``key`` (``obstacles[2].radius``) in the source file, or of its parent."""
        return _line(self.lines, key)

    def error(self, key: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` about ``key`` of this scenario's file."""
        return ScenarioError.one(self.source, key, message, self.line_of(key))


# --------------------------------------------------------------------------------------------
# Layer 1: YAML
# --------------------------------------------------------------------------------------------


class _Loader(yaml.SafeLoader):
    """Safe loader that also reads ``1e3`` and ``2.5E-4`` as numbers, as YAML 1.2 does."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)

_SCALAR_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}


class _YamlRefused(Exception):
    def __init__(self, key: str, message: str, line: int | None):
        super().__init__(message)
        self.problem = Problem(key, message, line)


def _tag(tag: str) -> str:
    return tag.replace("tag:yaml.org,2002:", "!!")


def _key_path(path: tuple[str | int, ...]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _expanded_size(node: yaml.Node, memo: dict[int, int]) -> int:
    """Number of values ``node`` becomes once aliases are expanded, without expanding them."""
    if id(node) in memo:
        return memo[id(node)]
    memo[id(node)] = 1  # a cycle counts once; cycles are refused later anyway
    if isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value)
    elif isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(v, memo) for v in node.value)
    else:
        size = 1
    memo[id(node)] = min(size, 10 * MAX_YAML_VALUES)
    return memo[id(node)]


def _convert(node: yaml.Node, path: tuple[str | int, ...], loader: _Loader,
             lines: dict[str, int], active: set[int]) -> Any:
    """Plain Python (dict / tuple / scalar) from a node, refusing anything unusual."""
    line = node.start_mark.line + 1
    key = _key_path(path)
    lines.setdefault(key, line)
    if id(node) in active:
        raise _YamlRefused(key, "refers to itself through a YAML alias", line)
    if isinstance(node, yaml.MappingNode):
        if node.tag != "tag:yaml.org,2002:map":
            raise _YamlRefused(key, f"tag {_tag(node.tag)!r} is not allowed in a scenario",
                              line)
        active.add(id(node))
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if not (isinstance(key_node, yaml.ScalarNode)
                    and key_node.tag == "tag:yaml.org,2002:str"):
                raise _YamlRefused(key, "keys must be plain words", key_node.start_mark.line + 1)
            name = key_node.value
            child = _key_path((*path, name))
            key_line = key_node.start_mark.line + 1
            if name in out:
                raise _YamlRefused(child, f"duplicate key {name!r} (first given on line "
                                   f"{lines[child]}); keep only one", key_line)
            lines[child] = key_line
            out[name] = _convert(value_node, (*path, name), loader, lines, active)
        active.discard(id(node))
        return out
    if isinstance(node, yaml.SequenceNode):
        if node.tag != "tag:yaml.org,2002:seq":
            raise _YamlRefused(key, f"tag {_tag(node.tag)!r} is not allowed in a scenario",
                              line)
        active.add(id(node))
        items = tuple(_convert(v, (*path, i), loader, lines, active)
                      for i, v in enumerate(node.value))
        active.discard(id(node))
        return items
    if node.tag not in _SCALAR_TAGS:
        raise _YamlRefused(key, f"tag {_tag(node.tag)!r} is not allowed in a scenario "
                           "(only plain numbers, strings, lists and mappings)", line)
    try:
        return loader.construct_object(node, deep=True)
    except (ValueError, OverflowError) as exc:
        raise _YamlRefused(key, f"cannot read {node.value[:40]!r} as a value ({exc})",
                           line) from None


def _read_yaml(path: Path) -> tuple[Any, dict[str, int]]:
    file = str(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ScenarioError.one(file, "", f"cannot read the file ({exc.strerror})") from None
    if path.is_dir():
        raise ScenarioError.one(file, "", "is a folder; give the path of a .yaml scenario file")
    if size > MAX_FILE_BYTES:
        raise ScenarioError.one(file, "", f"file is {size} bytes; scenarios are limited to "
                                f"{MAX_FILE_BYTES} bytes")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError.one(file, "", f"is not UTF-8 text ({exc.reason} at byte "
                                f"{exc.start})") from None
    except OSError as exc:
        raise ScenarioError.one(file, "", f"cannot read the file ({exc.strerror})") from None
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        what = " ".join(s for s in (exc.context, exc.problem) if s)
        raise ScenarioError.one(file, "", f"YAML syntax error: {what}", line) from None
    except yaml.YAMLError as exc:
        raise ScenarioError.one(file, "", f"YAML error: {exc}") from None
    except RecursionError:
        raise ScenarioError.one(file, "", "YAML is nested too deeply") from None
    finally:
        loader.dispose()
    if node is None:
        raise ScenarioError.one(file, "", "file is empty; a scenario needs at least the keys "
                                "name, area, start and goal")
    lines: dict[str, int] = {}
    try:
        size = _expanded_size(node, {})
        if size > MAX_YAML_VALUES:
            raise _YamlRefused("", f"expands to more than {MAX_YAML_VALUES} values through "
                               "YAML aliases (an alias bomb?); write the values out", 1)
        data = _convert(node, (), loader, lines, set())
    except _YamlRefused as exc:
        raise ScenarioError(file, exc.problem) from None
    except RecursionError:
        raise ScenarioError.one(file, "", "YAML is nested too deeply") from None
    return data, lines


# --------------------------------------------------------------------------------------------
# Layer 2: schema
# --------------------------------------------------------------------------------------------

Number = Annotated[float, Field(ge=-MAX_MAGNITUDE, le=MAX_MAGNITUDE)]
Positive = Annotated[float, Field(gt=0.0, le=MAX_MAGNITUDE)]
NonNegative = Annotated[float, Field(ge=0.0, le=MAX_MAGNITUDE)]
Pair = tuple[Number, Number]
AngleDeg = Annotated[float, Field(ge=-36000.0, le=36000.0)]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class AreaSpec(_Spec):
    x: Pair
    y: Pair


class VesselSpec(_Spec):
    preset: str = "kingfisher"
    mass: Positive | None = None
    inertia_z: Positive | None = None
    damping: tuple[Positive, Positive, Positive] | None = None
    half_beam_b: Positive | None = None
    length: Positive | None = None
    width: Positive | None = None
    thrust_min: Number | None = None
    thrust_max: Positive | None = None


class PoseSpec(_Spec):
    x: Number
    y: Number
    heading_deg: AngleDeg = 0.0


class CuboidSpec(_Spec):
    type: Literal["cuboid"]
    center: Pair
    size: tuple[Positive, Positive]
    yaw_deg: AngleDeg = 0.0


class CylinderSpec(_Spec):
    type: Literal["cylinder"]
    center: Pair
    radius: Positive


ObstacleSpec = Annotated[CuboidSpec | CylinderSpec, Field(discriminator="type")]
OBSTACLE_TYPES = ("cuboid", "cylinder")


class LimitsSpec(_Spec):
    surge: Pair = (-0.1, 1.7)
    sway: Pair = (-1.0, 1.0)
    yaw_rate_deg: tuple[AngleDeg, AngleDeg] = (-30.0, 30.0)
    segment_time_max: Annotated[float, Field(gt=0.0, le=1.0e5)] = 35.0
    surge_accel: Pair | None = None
    sway_accel: Pair | None = None
    yaw_accel_deg: tuple[AngleDeg, AngleDeg] | None = None


class PlannerSpec(_Spec):
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = 0
    iterations: Annotated[int, Field(ge=1, le=10_000_000)] = 2000
    step: Positive | None = None
    goal_bias: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.05
    variant: Literal["rrtstar", "informed"] = "rrtstar"
    time_budget_s: Annotated[float, Field(gt=0.0, le=1.0e5)] | None = None
    margin: NonNegative = 0.0
    rewire_factor: Annotated[float, Field(gt=1.0, le=100.0)] = 2.0


class OptimizerSpec(_Spec):
    mode: Literal["sequential", "joint"] = "sequential"
    model: Literal["fossen", "paper"] = "fossen"
    intervals: Annotated[int, Field(ge=4, le=1000)] = 40
    lambda_control: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = None
    lambda_acceleration: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = None


class CurrentSpec(_Spec):
    speed: NonNegative
    direction_deg: AngleDeg = 0.0  # where the water flows to, anticlockwise from east


class WindSpec(_Spec):
    force: NonNegative  # N
    direction_deg: AngleDeg = 0.0  # where the force pushes to, anticlockwise from east


class EnvironmentSpec(_Spec):
    current: CurrentSpec | None = None
    wind: WindSpec | None = None


class SimulationSpec(_Spec):
    model: Literal["rich", "planner"] = "rich"
    added_mass: tuple[NonNegative, NonNegative, NonNegative] = (5.0, 5.0, 1.0)
    quadratic_damping: tuple[NonNegative, NonNegative, NonNegative] = (0.0, 0.0, 0.0)
    thruster_time_constant: Annotated[float, Field(ge=0.0, le=10.0)] = 0.05
    dt: Annotated[float, Field(gt=0.0, le=0.1)] = 0.01
    settle_s: Annotated[float, Field(ge=0.0, le=60.0)] = 0.0


class CorridorSpec(_Spec):
    x_min: Number | None = None
    x_max: Number | None = None
    y_min: Number | None = None
    y_max: Number | None = None


class ScenarioSpec(_Spec):
    name: Annotated[str, Field(pattern=NAME_PATTERN, min_length=1, max_length=100)]
    area: AreaSpec
    vessel: str | VesselSpec = "kingfisher"
    start: PoseSpec
    goal: PoseSpec
    obstacles: tuple[ObstacleSpec, ...] = ()
    limits: LimitsSpec = LimitsSpec()
    planner: PlannerSpec = PlannerSpec()
    optimizer: OptimizerSpec = OptimizerSpec()
    waypoints: tuple[Pair, ...] | None = None
    corridors: tuple[CorridorSpec, ...] | None = None
    objective: Literal["min_control", "min_acceleration"] = "min_control"
    environment: EnvironmentSpec = EnvironmentSpec()
    simulation: SimulationSpec = SimulationSpec()


_UNION_TAGS = {"cuboid": CuboidSpec, "cylinder": CylinderSpec}


def _model_at(loc: tuple[str | int, ...]) -> type[BaseModel] | None:
    """The schema model that owns the mapping at ``loc`` (for "did you mean" suggestions)."""
    current: Any = ScenarioSpec
    for part in loc:
        if isinstance(current, type) and issubclass(current, BaseModel):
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


def _kind(value: Any) -> str:
    return {dict: "a mapping", tuple: "a list", str: "text", bool: "true/false",
            type(None): "nothing (null)", int: "a number", float: "a number"}.get(
                type(value), type(value).__name__)


def _message(err: dict[str, Any], loc: tuple[str | int, ...]) -> str:
    kind, value, ctx = err["type"], err.get("input"), err.get("ctx") or {}
    name = loc[-1] if loc else ""
    if kind == "extra_forbidden":
        model = _model_at(loc[:-1])
        allowed = list(model.model_fields) if model else []
        parent = _key_path(loc[:-1]) or "the top level"
        close = difflib.get_close_matches(str(name), allowed, n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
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
        return f"expected {want}, got {_kind(value)} {_show(value)}"
    if kind == "int_from_float":
        return f"expected a whole number, got {_show(value)}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[kind]
        bound = next(iter(ctx.values()))
        return f"must be {op} {bound:g}, got {_show(value)}"
    if kind == "tuple_type":
        return f"expected a list, got {_kind(value)} {_show(value)}"
    if kind in ("too_short", "too_long"):
        want = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        return f"expected {want} values, got {ctx.get('actual_length', '?')}: {_show(value)}"
    if kind == "string_pattern_mismatch":
        return f"{_show(value)} must use only lower-case letters, digits, '_' and '-'"
    if kind == "string_type":
        return f"expected text, got {_kind(value)} {_show(value)}"
    if kind == "literal_error":
        return f"{_show(value)} is not allowed; use one of: {ctx.get('expected', '')}"
    if kind == "model_type" or kind == "model_attributes_type" or kind == "dict_type":
        return f"expected a mapping of keys, got {_kind(value)} {_show(value)}"
    return err["msg"]


def _schema_errors(exc: ValidationError, data: Any) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    seen: set[str] = set()
    errors = exc.errors()
    # `vessel` is `str | mapping`: report the branch the user chose, not both.
    for err in errors:
        loc = tuple(err["loc"])
        if loc and loc[0] == "vessel" and len(loc) > 1:
            branch_is_str = loc[1] == "str"
            if branch_is_str != isinstance(data.get("vessel"), str):
                continue
            loc = ("vessel", *loc[2:])
        loc = _display_loc(loc, data)
        key = _key_path(loc)
        text = _message(err, loc)
        if (key, text) not in seen:
            seen.add((key, text))
            out.append((key, text))
    return out


# --------------------------------------------------------------------------------------------
# Layer 3: meaning
# --------------------------------------------------------------------------------------------


def _range(pair: tuple[float, float], key: str, problems: list[tuple[str, str]],
           must_hold_zero: bool = False, strict: bool = True) -> None:
    lo, hi = pair
    if (lo >= hi) if strict else (lo > hi):
        problems.append((key, f"min must be less than max, got [{lo:g}, {hi:g}]"))
    elif must_hold_zero and not lo <= 0.0 <= hi:
        problems.append((key, f"[{lo:g}, {hi:g}] must include 0: the vessel starts and ends "
                         "at rest"))


def _build(spec: ScenarioSpec, file: str, lines: dict[str, int]) -> Scenario:
    problems: list[tuple[str, str]] = []
    _range(spec.area.x, "area.x", problems)
    _range(spec.area.y, "area.y", problems)
    area = Box(spec.area.x[0], spec.area.x[1], spec.area.y[0], spec.area.y[1])

    if isinstance(spec.vessel, str):
        preset, overrides = spec.vessel, {}
        preset_key = "vessel"
    else:
        preset = spec.vessel.preset
        overrides = {k: v for k in OVERRIDABLE
                     if (v := getattr(spec.vessel, k)) is not None}
        preset_key = "vessel.preset"
    vessel: Vessel | None = None
    if preset not in PRESETS:
        close = difflib.get_close_matches(preset, list(PRESETS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        problems.append((preset_key, f"unknown vessel preset {preset!r}{hint} "
                         f"(presets: {', '.join(PRESETS)})"))
    else:
        vessel = vessel_from(preset, **overrides)
        if not vessel.thrust_min <= 0.0 < vessel.thrust_max:
            problems.append(("vessel", f"thrust_min ({vessel.thrust_min:g} N) must be <= 0 < "
                             f"thrust_max ({vessel.thrust_max:g} N): the vessel must be able "
                             "to stop"))

    def pose(p: PoseSpec, key: str) -> Pose:
        if not area.contains((p.x, p.y)):
            problems.append((key, f"({p.x:g}, {p.y:g}) is outside the area "
                             f"x [{area.x_min:g}, {area.x_max:g}], "
                             f"y [{area.y_min:g}, {area.y_max:g}]"))
        return Pose(p.x, p.y, math.radians(p.heading_deg))

    start, goal = pose(spec.start, "start"), pose(spec.goal, "goal")
    if math.hypot(start.x - goal.x, start.y - goal.y) < 1e-6:
        problems.append(("goal", "is the same point as the start; a plan needs somewhere to go"))

    obstacles: list[Obstacle] = []
    for o in spec.obstacles:
        if isinstance(o, CuboidSpec):
            obstacles.append(Cuboid(o.center, o.size, math.radians(o.yaw_deg)))
        else:
            obstacles.append(Cylinder(o.center, o.radius))

    ls = spec.limits
    _range(ls.surge, "limits.surge", problems, must_hold_zero=True)
    _range(ls.sway, "limits.sway", problems, must_hold_zero=True)
    _range(ls.yaw_rate_deg, "limits.yaw_rate_deg", problems, must_hold_zero=True)
    for key, pair in (("limits.surge_accel", ls.surge_accel), ("limits.sway_accel", ls.sway_accel),
                      ("limits.yaw_accel_deg", ls.yaw_accel_deg)):
        if pair is not None:
            _range(pair, key, problems, must_hold_zero=True)

    def rad(pair: tuple[float, float] | None) -> tuple[float, float] | None:
        return None if pair is None else (math.radians(pair[0]), math.radians(pair[1]))

    limits = Limits(surge=ls.surge, sway=ls.sway, yaw_rate=rad(ls.yaw_rate_deg),
                    segment_time_max=ls.segment_time_max, surge_accel=ls.surge_accel,
                    sway_accel=ls.sway_accel, yaw_accel=rad(ls.yaw_accel_deg))

    waypoints = None
    if spec.waypoints is not None:
        waypoints = tuple((float(x), float(y)) for x, y in spec.waypoints)
        for i, w in enumerate(waypoints):
            if not area.contains(w):
                problems.append((f"waypoints[{i}]", f"({w[0]:g}, {w[1]:g}) is outside the area"))

    corridors = None
    if spec.corridors is not None:
        if waypoints is None:
            problems.append(("corridors", "given without waypoints; corridors are one per "
                             "segment, so give the waypoints too"))
        elif len(spec.corridors) != len(waypoints) + 1:
            problems.append(("corridors", f"{len(spec.corridors)} corridors for "
                             f"{len(waypoints) + 1} segments; give one per segment"))
        else:
            points = [start.xy, *waypoints, goal.xy]
            boxes = []
            for i, c in enumerate(spec.corridors):
                box = Box(area.x_min if c.x_min is None else c.x_min,
                          area.x_max if c.x_max is None else c.x_max,
                          area.y_min if c.y_min is None else c.y_min,
                          area.y_max if c.y_max is None else c.y_max)
                if box.x_min >= box.x_max or box.y_min >= box.y_max:
                    problems.append((f"corridors[{i}]", "min must be less than max"))
                elif not box.contains([points[i], points[i + 1]]):
                    problems.append((f"corridors[{i}]", f"does not hold its segment's ends "
                                     f"{points[i]} -> {points[i + 1]}; widen it"))
                boxes.append(box)
            corridors = tuple(boxes)

    if problems:
        raise ScenarioError(file, [Problem(k, m, _line(lines, k)) for k, m in problems])
    assert vessel is not None
    p = spec.planner
    planner = PlannerSettings(seed=p.seed, iterations=p.iterations, step=p.step,
                              goal_bias=p.goal_bias, variant=p.variant,
                              time_budget_s=p.time_budget_s, margin=p.margin,
                              rewire_factor=p.rewire_factor)
    o = spec.optimizer
    optimizer = OptimizerSettings(mode=o.mode, model=o.model, intervals=o.intervals,
                                  lambda_control=o.lambda_control,
                                  lambda_acceleration=o.lambda_acceleration)
    env = spec.environment

    def vector(magnitude: float, direction_deg: float) -> tuple[float, float]:
        a = math.radians(direction_deg)
        return (magnitude * math.cos(a), magnitude * math.sin(a))

    environment = Environment(
        current=(0.0, 0.0) if env.current is None else vector(env.current.speed,
                                                               env.current.direction_deg),
        wind=(0.0, 0.0) if env.wind is None else vector(env.wind.force, env.wind.direction_deg))
    sim = spec.simulation
    simulation = SimulationSettings(model=sim.model, added_mass=sim.added_mass,
                                    quadratic_damping=sim.quadratic_damping,
                                    thruster_time_constant=sim.thruster_time_constant,
                                    dt=sim.dt, settle_s=sim.settle_s)
    return Scenario(name=spec.name, area=area, vessel=vessel, start=start, goal=goal,
                    obstacles=tuple(obstacles), limits=limits, planner=planner,
                    optimizer=optimizer, objective=spec.objective, waypoints=waypoints,
                    corridors=corridors, environment=environment, simulation=simulation,
                    source=file, lines=types.MappingProxyType(lines))


def _line(lines: Mapping[str, int], key: str) -> int | None:
    """Line of ``key`` or, if YAML never saw it (a missing key), of its nearest parent."""
    while key:
        if key in lines:
            return lines[key]
        parent = re.sub(r"(\.[^.\[]+|\[\d+\])$", "", key)
        key = "" if parent == key else parent
    return lines.get("")


def parse_scenario(data: Any, file: str = "<memory>",
                   lines: Mapping[str, int] | None = None) -> Scenario:
    """Validate already-parsed data (a mapping, as YAML gives it) into a :class:`Scenario`."""
    lines = dict(lines or {})
    if not isinstance(data, dict):
        raise ScenarioError.one(file, "", f"expected a mapping of keys (name, area, start, "
                                f"goal, ...) at the top level, got {_kind(data)}", lines.get(""))
    try:
        spec = ScenarioSpec.model_validate(_tuples(data))
    except ValidationError as exc:
        found = _schema_errors(exc, data)
        raise ScenarioError(file, [Problem(k, m, _line(lines, k)) for k, m in found]) from None
    return _build(spec, file, lines)


def _tuples(value: Any) -> Any:
    """Lists become tuples (what YAML reading gives; lets tests pass plain dicts and lists)."""
    if isinstance(value, dict):
        return {k: _tuples(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return tuple(_tuples(v) for v in value)
    return value


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file. Raises :class:`ScenarioError` naming file, key, line."""
    path = Path(path)
    data, lines = _read_yaml(path)
    return parse_scenario(data, str(path), lines)

"""The scenario schema: pydantic models of exactly the keys a scenario file may hold, and the
translation of pydantic's errors into messages a user can act on.

Strict types, finite numbers, positive sizes; unknown keys are refused with a suggestion.
Every default is taken from the frozen types in :mod:`asvtraj.scenario.records` (or, for keys in
degrees, from their constants there), so each is written once.

This module is longer than 400 lines: the models of every key and the translation of their
errors walk the same tree (``_model_at`` finds a key's model to suggest its spelling), and
split in two they would have to be kept in step by hand.
"""

from __future__ import annotations

import difflib
import types
import typing
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from asvtraj.scenario.records import (
    YAW_RATE_DEG,
    Limits,
    OptimizerSettings,
    PlannerSettings,
    SimulationSettings,
)
from asvtraj.scenario.safe_yaml import key_path

# Anything bigger than this (m, s, N ...) is a typo, not a harbour: 1e308 would overflow
# areas, and RRT* sampling a 1e12 m square is not a plan anyone wants.
MAX_MAGNITUDE = 1.0e6
NAME_PATTERN = r"^[a-z0-9_-]+$"
_LIMITS, _PLANNER = Limits(), PlannerSettings()
_OPTIMIZER, _SIMULATION = OptimizerSettings(), SimulationSettings()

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
    quadratic_damping: tuple[NonNegative, NonNegative, NonNegative] | None = None
    draught: Annotated[float, Field(ge=0.0, le=30.0)] | None = None  # m


Latitude = Annotated[float, Field(ge=-90.0, le=90.0)]
Longitude = Annotated[float, Field(ge=-180.0, le=180.0)]


class LatLonSpec(_Spec):
    """A WGS84 position in degrees (needs the scenario's ``origin``)."""

    lat: Latitude
    lon: Longitude


class PoseSpec(_Spec):
    """``{x, y}`` in local metres or, with an origin, ``{lat, lon}``; the loader insists on
    exactly one of the two."""

    x: Number | None = None
    y: Number | None = None
    lat: Latitude | None = None
    lon: Longitude | None = None
    heading_deg: AngleDeg = 0.0


Position = Pair | LatLonSpec


class CuboidSpec(_Spec):
    type: Literal["cuboid"]
    center: Pair
    size: tuple[Positive, Positive]
    yaw_deg: AngleDeg = 0.0


class CylinderSpec(_Spec):
    type: Literal["cylinder"]
    center: Pair
    radius: Positive


class PolygonSpec(_Spec):
    type: Literal["polygon"]
    points: Annotated[tuple[Position, ...], Field(min_length=3, max_length=100_000)]


ObstacleSpec = Annotated[CuboidSpec | CylinderSpec | PolygonSpec, Field(discriminator="type")]
OBSTACLE_TYPES = ("cuboid", "cylinder", "polygon")


class LimitsSpec(_Spec):
    surge: Pair = _LIMITS.surge
    sway: Pair = _LIMITS.sway
    yaw_rate_deg: tuple[AngleDeg, AngleDeg] = YAW_RATE_DEG
    segment_time_max: Annotated[float, Field(gt=0.0, le=1.0e5)] = _LIMITS.segment_time_max
    surge_accel: Pair | None = None
    sway_accel: Pair | None = None
    yaw_accel_deg: tuple[AngleDeg, AngleDeg] | None = None


class PlannerSpec(_Spec):
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = _PLANNER.seed
    iterations: Annotated[int, Field(ge=1, le=10_000_000)] | None = _PLANNER.iterations
    step: Positive | None = _PLANNER.step
    goal_bias: Annotated[float, Field(ge=0.0, lt=1.0)] = _PLANNER.goal_bias
    variant: Literal["rrtstar", "informed"] = _PLANNER.variant
    time_budget_s: Annotated[float, Field(gt=0.0, le=1.0e5)] | None = _PLANNER.time_budget_s
    margin: NonNegative | None = _PLANNER.margin
    rewire_factor: Annotated[float, Field(gt=1.0, le=100.0)] = _PLANNER.rewire_factor


class OptimizerSpec(_Spec):
    mode: Literal["sequential", "joint"] = _OPTIMIZER.mode
    model: Literal["fossen", "paper"] = _OPTIMIZER.model
    intervals: Annotated[int, Field(ge=4, le=1000)] = _OPTIMIZER.intervals
    lambda_control: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = _OPTIMIZER.lambda_control
    lambda_acceleration: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = \
        _OPTIMIZER.lambda_acceleration
    formulation: Literal["asvtraj", "paper"] = _OPTIMIZER.formulation
    cruise_speed: Annotated[float, Field(gt=0.0, le=100.0)] | None = _OPTIMIZER.cruise_speed
    thrust_reserve: Annotated[float, Field(ge=0.0, le=0.9)] | None = _OPTIMIZER.thrust_reserve
    thrust_weight: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = _OPTIMIZER.thrust_weight
    turn_cost_s: Annotated[float, Field(ge=0.0, le=1.0e4)] | None = _OPTIMIZER.turn_cost_s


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
    model: Literal["rich", "planner"] = _SIMULATION.model
    added_mass: tuple[NonNegative, NonNegative, NonNegative] = _SIMULATION.added_mass
    quadratic_damping: tuple[NonNegative, NonNegative, NonNegative] | None = \
        _SIMULATION.quadratic_damping
    thruster_time_constant: Annotated[float, Field(ge=0.0, le=10.0)] = \
        _SIMULATION.thruster_time_constant
    dt: Annotated[float, Field(gt=0.0, le=0.1)] = _SIMULATION.dt
    settle_s: Annotated[float, Field(ge=0.0, le=60.0)] = _SIMULATION.settle_s


class CorridorSpec(_Spec):
    x_min: Number | None = None
    x_max: Number | None = None
    y_min: Number | None = None
    y_max: Number | None = None


class TrackPointSpec(_Spec):
    t: Annotated[float, Field(ge=-1.0e5, le=1.0e5)]  # s from the departure
    x: Number
    y: Number


class TrafficSpec(_Spec):
    """A vessel at constant velocity (``x, y`` or ``lat, lon``, ``heading_deg``, ``speed``) or
    on a timed ``track``; the loader insists on one of the two."""

    name: Annotated[str, Field(min_length=1, max_length=100)]
    length: Positive
    width: Positive
    x: Number | None = None
    y: Number | None = None
    lat: Latitude | None = None
    lon: Longitude | None = None
    heading_deg: AngleDeg | None = None
    speed: Annotated[float, Field(ge=0.0, le=30.0)] | None = None  # m/s over ground
    track: Annotated[tuple[TrackPointSpec, ...], Field(min_length=2, max_length=100_000)] | \
        None = None


class ColregsSpec(_Spec):
    rules: bool = True
    safety_distance: Annotated[float, Field(ge=0.0, le=1.0e4)] | None = None


class ChartsSpec(_Spec):
    under_keel_clearance: Annotated[float, Field(ge=0.0, le=100.0)] = 0.3
    water_level: Annotated[float, Field(ge=-20.0, le=20.0)] = 0.0
    buoy_radius: Annotated[float, Field(gt=0.0, le=100.0)] = 2.0
    rock_radius: Annotated[float, Field(gt=0.0, le=100.0)] = 2.0
    line_width: Annotated[float, Field(gt=0.0, le=100.0)] = 2.0
    simplify: Annotated[float, Field(ge=0.0, le=50.0)] = 0.5


class ScenarioSpec(_Spec):
    name: Annotated[str, Field(pattern=NAME_PATTERN, min_length=1, max_length=100)]
    origin: LatLonSpec | None = None
    area: AreaSpec
    vessel: str | VesselSpec = "kingfisher"
    start: PoseSpec
    goal: PoseSpec
    obstacles: tuple[ObstacleSpec, ...] = ()
    obstacles_from: tuple[Annotated[str, Field(min_length=1)], ...] = ()
    limits: LimitsSpec = LimitsSpec()
    planner: PlannerSpec = PlannerSpec()
    optimizer: OptimizerSpec = OptimizerSpec()
    waypoints: tuple[Position, ...] | None = None
    corridors: tuple[CorridorSpec, ...] | None = None
    objective: Literal["min_control", "min_acceleration"] = "min_control"
    environment: EnvironmentSpec = EnvironmentSpec()
    simulation: SimulationSpec = SimulationSpec()
    traffic: tuple[TrafficSpec, ...] = ()
    traffic_from: tuple[Annotated[str, Field(min_length=1)], ...] = ()
    departure: Annotated[str, Field(min_length=1)] | None = None
    colregs: ColregsSpec = ColregsSpec()
    charts_from: tuple[Annotated[str, Field(min_length=1)], ...] = ()
    charts: ChartsSpec = ChartsSpec()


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
        want = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        return f"expected {want} values, got {ctx.get('actual_length', '?')}: {_show(value)}"
    if kind == "string_pattern_mismatch":
        return f"{_show(value)} must use only lower-case letters, digits, '_' and '-'"
    if kind == "string_type":
        return f"expected text, got {value_kind(value)} {_show(value)}"
    if kind == "literal_error":
        return f"{_show(value)} is not allowed; use one of: {ctx.get('expected', '')}"
    if kind == "model_type" or kind == "model_attributes_type" or kind == "dict_type":
        return f"expected a mapping of keys, got {value_kind(value)} {_show(value)}"
    return err["msg"]


def schema_errors(exc: ValidationError, data: Any) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    seen: set[str] = set()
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
        loc = _chosen_branch(loc, data)
        if loc is None:
            continue
        loc = _display_loc(loc, data)
        key = key_path(loc)
        text = _message({**err, "loc": tuple(err["loc"])}, loc)
        if (key, text) not in seen:
            seen.add((key, text))
            out.append((key, text))
    return _merge_misspelt(out)


def _chosen_branch(loc: tuple, data: Any) -> tuple | None:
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


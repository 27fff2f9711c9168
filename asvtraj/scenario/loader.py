"""Scenario files in, a validated :class:`~asvtraj.scenario.records.Scenario` out.

Reading happens in three layers, each refusing what it cannot vouch for:

1. **YAML** (:func:`asvtraj.scenario.safe_yaml.read_yaml`): plain tags only, no duplicate keys, no
   alias bombs, every key's line remembered.
2. **Schema** (:mod:`asvtraj.scenario.schema`): exactly the documented keys, strict types, finite
   numbers, positive sizes; unknown keys refused with a suggestion.
3. **Meaning** (:func:`_build`, here): degrees become radians here and nowhere else, presets
   are applied, and cross-field rules (area min < max, start inside the area, one corridor
   per segment) are checked.

Geometric checks that need the collision world (is the start's hull clear of obstacle 2?)
are done by :func:`asvtraj.world.space.check_endpoints`, which raises the same
:class:`ScenarioError`.
"""

from __future__ import annotations

import difflib
import math
import types
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, TypeVar

import shapely
from pydantic import ValidationError

from asvtraj.errors import Problem, ScenarioError
from asvtraj.geometry.obstacles import (
    Cuboid,
    Cylinder,
    Obstacle,
    polygon_obstacles,
    polygon_problem,
)
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.attribution import unique_credits
from asvtraj.scenario.charts import ChartSettings, chart_path, read_charts
from asvtraj.scenario.fairway_reader import read_fairways
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.geojson import read_geojson
from asvtraj.scenario.grounding import ChartWater, keep_afloat
from asvtraj.scenario.paths import tidy
from asvtraj.scenario.records import (
    Environment,
    Limits,
    OptimizerSettings,
    PlannerSettings,
    Pose,
    Scenario,
    SimulationSettings,
    line_of,
)
from asvtraj.scenario.safe_yaml import read_yaml
from asvtraj.scenario.schema import (
    CuboidSpec,
    CylinderSpec,
    LatLonSpec,
    PoseSpec,
    ScenarioSpec,
)
from asvtraj.scenario.schema_errors import schema_errors, value_kind
from asvtraj.scenario.traffic_reader import colregs_settings, read_traffic
from asvtraj.scenario.vessel import OVERRIDABLE, PRESETS, Vessel, vessel_from

T = TypeVar("T")


def _range(pair: tuple[float, float], key: str, problems: list[tuple[str, str]],
           must_hold_zero: bool = False, strict: bool = True) -> None:
    lo, hi = pair
    if (lo >= hi) if strict else (lo > hi):
        problems.append((key, f"min must be less than max, got [{lo:g}, {hi:g}]"))
    elif must_hold_zero and not lo <= 0.0 <= hi:
        problems.append((key, f"[{lo:g}, {hi:g}] must include 0: the vessel starts and ends "
                         "at rest"))


Problems = list[tuple[str, str]]  # (key path, what is wrong), gathered before raising


def _settings(cls: type[T], spec: object) -> T:
    """The frozen settings record ``cls`` from the schema's ``spec``: every field of the
    record taken by its name (the schema and the record share their keys)."""
    return cls(**{f.name: getattr(spec, f.name) for f in fields(cls)})  # type: ignore[arg-type]


def _vessel(spec: ScenarioSpec, problems: Problems) -> Vessel | None:
    """The vessel: a preset, with the scenario's overrides (None when the preset is unknown)."""
    if isinstance(spec.vessel, str):
        preset, overrides = spec.vessel, {}
        preset_key = "vessel"
    else:
        preset = spec.vessel.preset
        overrides = {k: v for k in OVERRIDABLE
                     if (v := getattr(spec.vessel, k)) is not None}
        preset_key = "vessel.preset"
    if preset not in PRESETS:
        close = difflib.get_close_matches(preset, list(PRESETS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        problems.append((preset_key, f"unknown vessel preset {preset!r}{hint} "
                         f"(presets: {', '.join(PRESETS)})"))
        return None
    vessel = vessel_from(preset, **overrides)
    if not vessel.thrust_min <= 0.0 < vessel.thrust_max:
        problems.append(("vessel", f"thrust_min ({vessel.thrust_min:g} N) must be <= 0 < "
                         f"thrust_max ({vessel.thrust_max:g} N): the vessel must be able "
                         "to stop"))
    return vessel


@dataclass(frozen=True)
class _Places:
    """Positions in the scenario's frame: local metres, or lat/lon with an origin."""

    area: Box
    frame: LocalFrame | None
    problems: Problems

    def position(self, p: tuple[float, float] | LatLonSpec, key: str) -> tuple[float, float]:
        """Local metres of a position given either way (lat/lon needs the origin)."""
        if not isinstance(p, LatLonSpec):
            return (float(p[0]), float(p[1]))
        if self.frame is None:
            self.problems.append((key, "lat/lon needs the scenario's origin: add origin: "
                                  "{lat: .., lon: ..} at the top level (or give x, y in "
                                  "metres)"))
            return (math.nan, math.nan)
        return self.frame.point(p.lat, p.lon)

    def pose(self, p: PoseSpec, key: str) -> Pose:
        local, geographic = (p.x, p.y), (p.lat, p.lon)
        given = [any(v is not None for v in pair) for pair in (local, geographic)]
        if given[0] == given[1] or None in (local if given[0] else geographic):
            self.problems.append((key, "give either x and y (metres) or lat and lon "
                                  "(degrees, with an origin), not both or a mix"))
            return Pose(math.nan, math.nan, 0.0)
        if p.x is None:
            assert p.lat is not None and p.lon is not None  # one pair, whole: checked above
            x, y = self.position(LatLonSpec(lat=p.lat, lon=p.lon), key)
        else:
            assert p.y is not None
            x, y = p.x, p.y
        area = self.area
        if math.isfinite(x) and not area.contains((x, y)):
            self.problems.append((key, f"({x:g}, {y:g}) is outside the area "
                                  f"x [{area.x_min:g}, {area.x_max:g}], "
                                  f"y [{area.y_min:g}, {area.y_max:g}]"))
        return Pose(x, y, math.radians(p.heading_deg))


def _start_velocity(spec: ScenarioSpec, limits_spec: Any, problems: Problems
                    ) -> tuple[float, float, float]:
    """The start's velocity through the water (u, v m/s, r rad/s), within the limits."""
    s = spec.start
    for name, value, (lo, hi) in (("surge", s.surge, limits_spec.surge),
                                  ("sway", s.sway, limits_spec.sway),
                                  ("yaw_rate_deg", s.yaw_rate_deg, limits_spec.yaw_rate_deg)):
        if value != 0.0 and not lo <= value <= hi:  # at rest: the limits' own check says
            problems.append((f"start.{name}", f"{value:g} is outside limits.{name} "
                             f"[{lo:g}, {hi:g}]; a start must be within the limits"))
    return (float(s.surge), float(s.sway), math.radians(s.yaw_rate_deg))


def _obstacles(spec: ScenarioSpec, places: _Places) -> list[Obstacle]:
    """The obstacles written in the scenario, in order."""
    obstacles: list[Obstacle] = []
    for i, o in enumerate(spec.obstacles):
        if isinstance(o, CuboidSpec):
            obstacles.append(Cuboid(o.center, o.size, math.radians(o.yaw_deg)))
        elif isinstance(o, CylinderSpec):
            obstacles.append(Cylinder(o.center, o.radius))
        else:
            key = f"obstacles[{i}].points"
            points = [places.position(p, f"{key}[{k}]") for k, p in enumerate(o.points)]
            if any(math.isnan(p[0]) for p in points):
                continue
            problem = polygon_problem(points)
            if problem:
                places.problems.append((key, problem))
                continue
            obstacles.append(polygon_obstacles(shapely.Polygon(points))[0])
    return obstacles


def _limits(spec: ScenarioSpec, problems: Problems) -> Limits:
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

    yaw_rate = rad(ls.yaw_rate_deg)
    assert yaw_rate is not None
    return Limits(surge=ls.surge, sway=ls.sway, yaw_rate=yaw_rate,
                  segment_time_max=ls.segment_time_max, surge_accel=ls.surge_accel,
                  sway_accel=ls.sway_accel, yaw_accel=rad(ls.yaw_accel_deg))


def _waypoints(spec: ScenarioSpec, places: _Places) -> tuple[tuple[float, float], ...] | None:
    if spec.waypoints is None:
        return None
    waypoints = tuple(places.position(w, f"waypoints[{i}]")
                      for i, w in enumerate(spec.waypoints))
    for i, w in enumerate(waypoints):
        if math.isfinite(w[0]) and not places.area.contains(w):
            places.problems.append((f"waypoints[{i}]",
                                    f"({w[0]:g}, {w[1]:g}) is outside the area"))
    return waypoints


def _corridors(spec: ScenarioSpec, area: Box, points: list[tuple[float, float]] | None,
               problems: Problems) -> tuple[Box, ...] | None:
    """The given corridors, one per segment of the given waypoints ``points`` (start,
    waypoints, goal), a missing side the area's."""
    if spec.corridors is None:
        return None
    if points is None:
        problems.append(("corridors", "given without waypoints; corridors are one per "
                         "segment, so give the waypoints too"))
        return None
    if len(spec.corridors) != len(points) - 1:
        problems.append(("corridors", f"{len(spec.corridors)} corridors for "
                         f"{len(points) - 1} segments; give one per segment"))
        return None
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
    return tuple(boxes)


def _environment(spec: ScenarioSpec) -> Environment:
    env = spec.environment

    def vector(magnitude: float, direction_deg: float) -> tuple[float, float]:
        a = math.radians(direction_deg)
        return (magnitude * math.cos(a), magnitude * math.sin(a))

    return Environment(
        current=(0.0, 0.0) if env.current is None else vector(env.current.speed,
                                                               env.current.direction_deg),
        wind=(0.0, 0.0) if env.wind is None else vector(env.wind.force, env.wind.direction_deg))


def _build(spec: ScenarioSpec, file: str, lines: dict[str, int]) -> Scenario:
    """The scenario of a schema-valid ``spec``: every problem found is gathered, and all are
    raised at once (:class:`ScenarioError`), each with its key and line."""
    problems: Problems = []
    _range(spec.area.x, "area.x", problems)
    _range(spec.area.y, "area.y", problems)
    area = Box(spec.area.x[0], spec.area.x[1], spec.area.y[0], spec.area.y[1])
    vessel = _vessel(spec, problems)
    frame = None if spec.origin is None else LocalFrame(spec.origin.lat, spec.origin.lon)
    places = _Places(area, frame, problems)
    start, goal = places.pose(spec.start, "start"), places.pose(spec.goal, "goal")
    start_velocity = _start_velocity(spec, limits_spec=spec.limits, problems=problems)
    if math.hypot(start.x - goal.x, start.y - goal.y) < 1e-6:  # False for NaN
        problems.append(("goal", "is the same point as the start; a plan needs somewhere to go"))

    obstacles = _obstacles(spec, places)
    credits: list[str | None] = []  # what the data's licences ask to credit
    if spec.obstacles_from and frame is None:
        problems.append(("obstacles_from", "GeoJSON is in lat/lon: add origin: {lat: .., "
                         "lon: ..} at the top level to place it"))
    elif spec.obstacles_from and not problems:
        here = Path(file).parent
        assert frame is not None  # refused above
        for name in spec.obstacles_from:
            geojson = read_geojson(here / name, frame, area)
            obstacles.extend(geojson.obstacles)
            credits.append(geojson.attribution)
    chart = None
    charts: list[Path] | None = [] if spec.charts_from else None  # for the fairways' layers
    if spec.charts_from and frame is None:
        problems.append(("charts_from", "charts are placed in lat/lon: add origin: {lat: .., "
                         "lon: ..} at the top level"))
    elif spec.charts_from and not problems and vessel is not None:
        here = Path(file).parent
        assert frame is not None  # refused above
        charts = [chart_path(name, here) for name in spec.charts_from]
        chart = read_charts(charts, frame, area, vessel.draught,
                            ChartSettings(**spec.charts.model_dump()),
                            tuple(f.chart_layer for f in spec.colregs.fairways
                                  if f.chart_layer is not None))
        obstacles.extend(chart.obstacles)
        credits.extend(chart.attribution)

    limits = _limits(spec, problems)
    waypoints = _waypoints(spec, places)
    corridors = _corridors(spec, area, None if waypoints is None else
                           [start.xy, *waypoints, goal.xy], problems)
    traffic, traffic_sources, traffic_notes = read_traffic(
        spec.traffic, spec.traffic_from, spec.departure, file, frame, area, start, vessel,
        problems, lambda k: line_of(lines, k))
    fairways = read_fairways(spec.colregs.fairways, places.position, area, frame, charts,
                             problems)
    if problems:
        raise ScenarioError(file, [Problem(k, m, line_of(lines, k)) for k, m in problems])
    assert vessel is not None
    traffic, afloat_notes = keep_afloat(traffic, tuple(obstacles), None if chart is None else
                                        ChartWater.of(chart.record, chart.land, chart.depths))
    return Scenario(name=spec.name, area=area, vessel=vessel, start=start, goal=goal,
                    obstacles=tuple(obstacles), limits=limits, start_velocity=start_velocity,
                    planner=_settings(PlannerSettings, spec.planner),
                    optimizer=_settings(OptimizerSettings, spec.optimizer),
                    objective=spec.objective, waypoints=waypoints,
                    corridors=corridors, environment=_environment(spec),
                    simulation=_settings(SimulationSettings, spec.simulation),
                    origin=frame, traffic=traffic, colregs=colregs_settings(spec.colregs, fairways),
                    departure=spec.departure, traffic_sources=traffic_sources,
                    charts=None if chart is None else chart.record,
                    chart_depths=() if chart is None else chart.depths,
                    chart_land=None if chart is None else chart.land,
                    attribution=unique_credits(credits),
                    notes=(*traffic_notes, *afloat_notes), source=file,
                    lines=types.MappingProxyType(lines))


def parse_scenario(data: Any, file: str = "<memory>",
                   lines: Mapping[str, int] | None = None) -> Scenario:
    """Validate already-parsed data (a mapping, as YAML gives it) into a :class:`Scenario`."""
    lines = dict(lines or {})
    if not isinstance(data, dict):
        raise ScenarioError.one(file, "", f"expected a mapping of keys (name, area, start, "
                                f"goal, ...) at the top level, got {value_kind(data)}",
                                lines.get(""))
    try:
        spec = ScenarioSpec.model_validate(_tuples(data))
    except ValidationError as exc:
        found = schema_errors(exc, data)
        raise ScenarioError(file, [Problem(k, m, line_of(lines, k)) for k, m in found]) from None
    scenario = _build(spec, file, lines)
    note = _radians_note(data)
    return replace(scenario, notes=(note, *scenario.notes)) if note else scenario


def _angles(value: Any, under_deg: bool = False) -> list[float]:
    """Every number under a key ending in ``_deg``."""
    if isinstance(value, dict):
        return [a for k, v in value.items() for a in _angles(v, str(k).endswith("_deg"))]
    if isinstance(value, (list, tuple)):
        return [a for v in value for a in _angles(v, under_deg)]
    if under_deg and isinstance(value, (int, float)) and not isinstance(value, bool):
        return [float(value)]
    return []


def _radians_note(data: Any) -> str | None:
    """A warning when the file's angles look like radians: every one within +-2 pi, at
    least one not zero, and none a whole number of degrees."""
    angles = _angles(data)
    if not angles or not any(angles) or any(abs(a) > 2 * math.pi for a in angles) or \
            any(abs(a - round(a)) < 1e-9 and a != 0 for a in angles):
        return None
    shown = ", ".join(f"{a:g}" for a in angles[:4])
    return (f"every angle in this file ({shown}{', ...' if len(angles) > 4 else ''}) is "
            "within +-2 pi and none is a whole number of degrees: were they written in "
            "radians? Keys ending in _deg are read as degrees.")


def _tuples(value: Any) -> Any:
    """Lists become tuples (what YAML reading gives; lets tests pass plain dicts and lists)."""
    if isinstance(value, dict):
        return {k: _tuples(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return tuple(_tuples(v) for v in value)
    return value


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file. Raises :class:`ScenarioError` naming file, key, line."""
    path = tidy(path)
    data, lines = read_yaml(path)
    return parse_scenario(data, str(path), lines)

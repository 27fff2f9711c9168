"""The scenario schema: pydantic models of exactly the keys a scenario file may hold (their
errors become messages a user can act on in :mod:`asvtraj.scenario.schema_errors`).

Strict types, finite numbers, positive sizes; unknown keys are refused with a suggestion.
Every default is taken from the frozen types in :mod:`asvtraj.scenario.records` (or, for keys in
degrees, from their constants there), so each is written once; so is each key's description,
from which :mod:`asvtraj.scenario.schema_doc` writes ``docs/scenario.md``'s key reference.

This module is longer than 400 lines: it is every key of the file, each with its type, its
default and its description, and they read best together.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from asvtraj.scenario.records import (
    CRUISE_SPEED_CAP,
    CRUISE_THRUST_SHARE,
    DRAUGHT_PER_LENGTH,
    THRUST_RESERVE,
    TRACKING_ALLOWANCE,
    YAW_RATE_DEG,
    Limits,
    OptimizerSettings,
    PlannerSettings,
    SimulationSettings,
)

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


def _key(default: Any = ..., text: str = "") -> Any:  # a key's default and its description
    return Field(default, description=text)


class AreaSpec(_Spec):
    x: Pair = _key(text="[west, east] edges, m.")
    y: Pair = _key(text="[south, north] edges, m.")


class VesselSpec(_Spec):
    preset: str = _key("kingfisher", "The preset whose numbers the other keys replace.")
    mass: Positive | None = _key(None, "kg (M11 = M22 of the rigid-body inertia).")
    inertia_z: Positive | None = _key(None, "Yaw moment of inertia Iz, kg m^2.")
    damping: tuple[Positive, Positive, Positive] | None = _key(
        None, "Linear damping [Xu, Yv, Nr]: N s/m, N s/m, N m s/rad.")
    half_beam_b: Positive | None = _key(None, "Thruster lever arm b, m: yaw moment b (F1 - F2).")
    length: Positive | None = _key(None, "Hull footprint length, bow to stern, m.")
    width: Positive | None = _key(None, "Hull footprint width (beam), m.")
    thrust_min: Number | None = _key(None, "Least thrust per thruster, N (negative: astern).")
    thrust_max: Positive | None = _key(None, "Most thrust per thruster, N.")
    quadratic_damping: tuple[NonNegative, NonNegative, NonNegative] | None = _key(
        None, "Quadratic damping [X_u|u|, Y_v|v|, N_r|r|]: N s^2/m^2, N s^2/m^2, N m s^2/rad^2.")
    draught: Annotated[float, Field(ge=0.0, le=30.0)] | None = _key(None, "m below the waterline.")


Latitude = Annotated[float, Field(ge=-90.0, le=90.0)]
Longitude = Annotated[float, Field(ge=-180.0, le=180.0)]


class LatLonSpec(_Spec):
    """A WGS84 position in degrees (needs the scenario's ``origin``)."""

    lat: Latitude = _key(text="Latitude, degrees north (WGS84).")
    lon: Longitude = _key(text="Longitude, degrees east (WGS84).")


class PoseSpec(_Spec):
    """``{x, y}`` in local metres or, with an origin, ``{lat, lon}``; the loader insists on
    exactly one of the two."""

    x: Number | None = _key(None, "East, m (or give lat and lon).")
    y: Number | None = _key(None, "North, m.")
    lat: Latitude | None = _key(None, "Latitude, degrees (needs origin).")
    lon: Longitude | None = _key(None, "Longitude, degrees (needs origin).")
    heading_deg: AngleDeg = _key(
        0.0, "Heading, degrees anticlockwise from east (a compass course is 90 - heading_deg).")


class StartSpec(PoseSpec):
    """The start: a pose, and (a moving start) the velocity through the water it starts at."""

    surge: Number = _key(0.0, "u, m/s through the water at the start (0: at rest).")
    sway: Number = _key(0.0, "v, m/s to port through the water at the start.")
    yaw_rate_deg: AngleDeg = _key(0.0, "r, deg/s anticlockwise at the start.")


Position = Pair | LatLonSpec


class CuboidSpec(_Spec):
    """A rectangle, turned about its centre."""

    type: Literal["cuboid"] = _key(text="The shape.")
    center: Pair = _key(text="Its centre [x, y], m.")
    size: tuple[Positive, Positive] = _key(text="[x-extent, y-extent] before the turn, m.")
    yaw_deg: AngleDeg = _key(0.0, "Its turn, degrees anticlockwise.")


class CylinderSpec(_Spec):
    """A disc (a buoy, a pile, a rock)."""

    type: Literal["cylinder"] = _key(text="The shape.")
    center: Pair = _key(text="Its centre [x, y], m.")
    radius: Positive = _key(text="m.")


class PolygonSpec(_Spec):
    """Any simple polygon, convex or not."""

    type: Literal["polygon"] = _key(text="The shape.")
    points: Annotated[tuple[Position, ...], Field(min_length=3, max_length=100_000)] = _key(
        text="Vertices [x, y] or {lat, lon}, either way round; it may not cross or touch itself.")


ObstacleSpec = Annotated[CuboidSpec | CylinderSpec | PolygonSpec, Field(discriminator="type")]
OBSTACLE_TYPES = ("cuboid", "cylinder", "polygon")


class LimitsSpec(_Spec):
    surge: Pair = _key(_LIMITS.surge, "Surge (forward) speed u [least, most], m/s.")
    sway: Pair = _key(_LIMITS.sway, "Sway (to port) speed v [least, most], m/s.")
    yaw_rate_deg: tuple[AngleDeg, AngleDeg] = _key(YAW_RATE_DEG, "Yaw rate r [least, most], deg/s.")
    segment_time_max: Annotated[float, Field(gt=0.0, le=1.0e5)] = _key(
        _LIMITS.segment_time_max, "T, the longest one segment may take, s.")
    surge_accel: Pair | None = _key(None, "Surge acceleration bounds, m/s^2; null: none.")
    sway_accel: Pair | None = _key(None, "Sway acceleration bounds, m/s^2; null: none.")
    yaw_accel_deg: tuple[AngleDeg, AngleDeg] | None = _key(None, "Yaw acceleration range, deg/s^2.")


class PlannerSpec(_Spec):
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = _key(
        _PLANNER.seed, "The RRT*'s random seed (--seed replaces it).")
    iterations: Annotated[int, Field(ge=1, le=10_000_000)] | None = _key(
        _PLANNER.iterations, "Exact RRT* iterations; null: until the route's cost stops improving.")
    step: Positive | None = _key(
        _PLANNER.step, "Longest edge, m; null: a tenth of the area's diagonal (less in clutter).")
    goal_bias: Annotated[float, Field(ge=0.0, lt=1.0)] = _key(
        _PLANNER.goal_bias, "Share of samples drawn at the goal.")
    variant: Literal["rrtstar", "informed"] = _key(
        _PLANNER.variant, "informed: sample the informed ellipse once a path exists.")
    time_budget_s: Annotated[float, Field(gt=0.0, le=1.0e5)] | None = _key(
        _PLANNER.time_budget_s, "Wall-clock cap on the RRT*, s; it makes runs machine-dependent.")
    margin: NonNegative | None = _key(
        _PLANNER.margin, "m kept beyond the hull's disc; null: 0.3 m, kept where the water allows.")
    rewire_factor: Annotated[float, Field(gt=1.0, le=100.0)] = _key(
        _PLANNER.rewire_factor, "The rewiring radius over its theoretical lower bound.")


class OptimizerSpec(_Spec):
    mode: Literal["sequential", "joint"] = _key(
        _OPTIMIZER.mode, "joint: the whole route in one NLP; sequential: segment by segment.")
    model: Literal["fossen", "paper"] = _key(
        _OPTIMIZER.model, "Coriolis matrix: Fossen's skew-symmetric one or the paper's.")
    intervals: Annotated[int, Field(ge=4, le=1000)] = _key(
        _OPTIMIZER.intervals, "Most collocation intervals a segment gets (one per 0.5 m of route).")
    lambda_control: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = _key(
        _OPTIMIZER.lambda_control, "min_control's time weight (formulation paper); null: 0.791188.")
    lambda_acceleration: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = _key(
        _OPTIMIZER.lambda_acceleration, "Time weight of min_acceleration; null: 3.35627e-05.")
    formulation: Literal["asvtraj", "paper"] = _key(
        _OPTIMIZER.formulation, "asvtraj: time term from the cruise speed; paper: the paper's.")
    cruise_speed: Annotated[float, Field(gt=0.0, le=100.0)] | None = _key(
        _OPTIMIZER.cruise_speed, "m/s at which straight running costs least; null: the speed "
        f"taking {CRUISE_THRUST_SHARE:.0%} of forward thrust, at most {CRUISE_SPEED_CAP:g} m/s.")
    thrust_reserve: Annotated[float, Field(ge=0.0, le=0.9)] | None = _key(
        _OPTIMIZER.thrust_reserve, "Share of each thruster's limit left to the controller; "
        f"null: {THRUST_RESERVE:g} with formulation asvtraj, 0 with paper.")
    thrust_weight: Annotated[float, Field(ge=0.0, le=1.0e6)] | None = _key(
        _OPTIMIZER.thrust_weight, "min_acceleration's thrust-term weight (asvtraj); null: 2.5e-05.")
    turn_cost_s: Annotated[float, Field(ge=0.0, le=1.0e4)] | None = _key(
        _OPTIMIZER.turn_cost_s, "s/rad turned; null: 4 for min_control, 10 for min_acceleration.")


class CurrentSpec(_Spec):
    speed: NonNegative = _key(text="m/s.")
    direction_deg: AngleDeg = _key(0.0, "Where the water flows to, deg anticlockwise from east.")


class WindSpec(_Spec):
    force: NonNegative = _key(text="N, a constant force on the hull.")
    direction_deg: AngleDeg = _key(0.0, "Where it pushes to, deg anticlockwise from east.")


class EnvironmentSpec(_Spec):
    current: CurrentSpec | None = _key(None, "A uniform, steady current; null: still water.")
    wind: WindSpec | None = _key(None, "The wind; null: none.")


class SimulationSpec(_Spec):
    model: Literal["rich", "planner"] = _key(
        _SIMULATION.model, "rich: added mass, thruster lag, saturation; planner: the planner's.")
    added_mass: tuple[NonNegative, NonNegative, NonNegative] = _key(
        _SIMULATION.added_mass, "Added mass [X_udot, Y_vdot, N_rdot]: kg, kg, kg m^2.")
    quadratic_damping: tuple[NonNegative, NonNegative, NonNegative] | None = _key(
        _SIMULATION.quadratic_damping, "[X_u|u|, Y_v|v|, N_r|r|]; null: the vessel's own.")
    thruster_time_constant: Annotated[float, Field(ge=0.0, le=10.0)] = _key(
        _SIMULATION.thruster_time_constant, "First-order thruster lag, s.")
    dt: Annotated[float, Field(gt=0.0, le=0.1)] = _key(
        _SIMULATION.dt, "The controller's period and the integrator's step, s.")
    settle_s: Annotated[float, Field(ge=0.0, le=60.0)] = _key(
        _SIMULATION.settle_s, "Seconds sailed on after the plan's end.")


class CorridorSpec(_Spec):
    x_min: Number | None = _key(None, "m; null: the area's.")
    x_max: Number | None = _key(None, "m; null: the area's.")
    y_min: Number | None = _key(None, "m; null: the area's.")
    y_max: Number | None = _key(None, "m; null: the area's.")


class TrackPointSpec(_Spec):
    t: Annotated[float, Field(ge=-1.0e5, le=1.0e5)] = _key(text="s from the departure, increasing.")
    x: Number = _key(text="East, m.")
    y: Number = _key(text="North, m.")


class TrafficSpec(_Spec):
    """A vessel at constant velocity (``x, y`` or ``lat, lon``, ``heading_deg``, ``speed``) or
    on a timed ``track``; the loader insists on one of the two."""

    name: Annotated[str, Field(min_length=1, max_length=100)] = _key(text="A name of its own.")
    length: Positive = _key(text="Hull length, m.")
    width: Positive = _key(text="Hull width, m.")
    draught: Annotated[float, Field(gt=0.0, le=30.0)] | None = _key(
        None, "m, for the check against shallow water; null: its length x "
        f"{DRAUGHT_PER_LENGTH:g}.")
    x: Number | None = _key(None, "East at t = 0, m.")
    y: Number | None = _key(None, "North at t = 0, m.")
    lat: Latitude | None = _key(None, "Latitude at t = 0, degrees (needs origin).")
    lon: Longitude | None = _key(None, "Longitude at t = 0, degrees (needs origin).")
    heading_deg: AngleDeg | None = _key(None, "Course over ground, deg anticlockwise from east.")
    speed: Annotated[float, Field(ge=0.0, le=30.0)] | None = _key(None, "m/s over ground.")
    track: Annotated[tuple[TrackPointSpec, ...], Field(min_length=2, max_length=100_000)] | \
        None = _key(None, "Timed positions: linear between them, at constant velocity beyond.")


class FairwaySpec(_Spec):
    """A narrow channel or fairway (Rule 9): an outline of its own (``polygon``) or every
    polygon of a layer of the scenario's charts (``chart_layer``); the loader insists on
    exactly one of the two."""

    name: Annotated[str, Field(min_length=1, max_length=100)] | None = _key(
        None, "Its name in reports; null: fairways[i] (a chart feature's OBJNAM if it has one).")
    polygon: Annotated[tuple[Position, ...], Field(min_length=3, max_length=100_000)] | None = \
        _key(None, "Its outline, [x, y] or {lat, lon}; it may not cross or touch itself.")
    chart_layer: Annotated[str, Field(min_length=1, max_length=100)] | None = _key(
        None, "Or: every polygon of this layer of charts_from (S-57 FAIRWY, DWRTCL, TSSLPT ...).")
    direction_deg: AngleDeg | None = _key(
        None, "Its axis, deg anticlockwise from east; null: its minimum rectangle's long axis.")
    one_way: bool = _key(False, "true: traffic in it sails along direction_deg only (needs it).")


class ColregsSpec(_Spec):
    rules: bool = _key(True, "true: keep Rules 13-17 and the distance; false: the distance alone.")
    safety_distance: Annotated[float, Field(ge=0.0, le=1.0e4)] | None = _key(
        "auto", "Hull-to-hull distance kept, m all round; auto (or null): a ship domain per "
        f"vessel, from its length and speed, at least own length + {TRACKING_ALLOWANCE:g} m.")

    fairways: tuple[FairwaySpec, ...] = _key(
        (), "Narrow channels or fairways (Rule 9): own ship keeps to their starboard side, "
        "crosses them square and does not impede larger vessels in them.")

    @field_validator("safety_distance", mode="before")
    @classmethod
    def _auto(cls, value: object) -> object:
        return None if value == "auto" else value


class ChartsSpec(_Spec):
    under_keel_clearance: Annotated[float, Field(ge=0.0, le=100.0)] = _key(
        0.3, "m kept under the keel: water shallower than draught + this is an obstacle.")
    water_level: Annotated[float, Field(ge=-20.0, le=20.0)] = _key(
        0.0, "m above chart datum, added to charted depths (0, the datum, is cautious).")
    buoy_radius: Annotated[float, Field(gt=0.0, le=100.0)] = _key(2.0, "Disc a buoy becomes, m.")
    rock_radius: Annotated[float, Field(gt=0.0, le=100.0)] = _key(2.0, "Disc a rock becomes, m.")
    line_width: Annotated[float, Field(gt=0.0, le=100.0)] = _key(2.0, "Width of a charted line, m.")
    simplify: Annotated[float, Field(ge=0.0, le=50.0)] = _key(0.5, "Outward simplification, m.")


class ScenarioSpec(_Spec):
    name: Annotated[str, Field(pattern=NAME_PATTERN, min_length=1, max_length=100)] = _key(
        text="The output folder's name: lower-case letters, digits, _ and -.")
    origin: LatLonSpec | None = _key(
        None, "The local frame's origin (east-north-up); positions may then be {lat, lon}.")
    area: AreaSpec = _key(text="The navigable rectangle; its edge is a wall.")
    vessel: str | VesselSpec = _key("kingfisher", "A preset, or a preset with numbers replaced.")
    start: StartSpec = _key(text="Where the plan starts: at rest, or at a given velocity.")
    goal: PoseSpec = _key(text="Where it ends, at rest over ground (holding station in a current).")
    obstacles: tuple[ObstacleSpec, ...] = _key((), "Cuboids, cylinders, polygons.")
    obstacles_from: tuple[Annotated[str, Field(min_length=1)], ...] = _key(
        (), "GeoJSON files of obstacles (RFC 7946), relative to the scenario; needs origin.")
    limits: LimitsSpec = _key(LimitsSpec(), "Speed, yaw-rate and segment-time bounds.")
    planner: PlannerSpec = _key(PlannerSpec(), "The RRT* front-end.")
    optimizer: OptimizerSpec = _key(OptimizerSpec(), "The collocation back-end.")
    waypoints: tuple[Position, ...] | None = _key(
        None, "Given waypoints, [x, y] or {lat, lon}: the front-end is skipped.")
    corridors: tuple[CorridorSpec, ...] | None = _key(
        None, "Given corridors, one box per segment (needs waypoints).")
    objective: Literal["min_control", "min_acceleration"] = _key(
        "min_control", "The objective planned when --objective is not given.")
    environment: EnvironmentSpec = _key(EnvironmentSpec(), "The current and the wind.")
    simulation: SimulationSpec = _key(SimulationSpec(), "The simulated boat.")
    traffic: tuple[TrafficSpec, ...] = _key((), "Other vessels.")
    traffic_from: tuple[Annotated[str, Field(min_length=1)], ...] = _key(
        (), "AIS recordings (NMEA 0183 or CSV), relative to the scenario; needs origin, departure.")
    departure: Annotated[str, Field(min_length=1)] | None = _key(
        None, "When t = 0 is: UTC, ISO 8601 (2020-01-02T08:40:00Z).")
    colregs: ColregsSpec = _key(ColregsSpec(), "Keeping clear of other vessels.")
    charts_from: tuple[Annotated[str, Field(min_length=1)], ...] = _key(
        (), "Charts GDAL reads (S-57, FileGDB, .osm.pbf ...) or package:DIST/PATH; needs origin.")
    charts: ChartsSpec = _key(ChartsSpec(), "How chart features become obstacles.")

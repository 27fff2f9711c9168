"""The scenario as every algorithm sees it: frozen dataclasses, SI units, radians.

Reading a file into these types is :mod:`asvtraj.scenario.loader`'s job (with
:mod:`asvtraj.scenario.safe_yaml` and :mod:`asvtraj.scenario.schema`); the planner's modules import
only this one. The defaults written here are the only copy: the schema takes its defaults from
these classes.

Terms: a *waypoint* is a point the trajectory must pass; a *segment* is the part of the
trajectory between two consecutive points of start, waypoints..., goal; a *corridor* is the box
the centre of the vessel must stay in during one segment.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Any

from asvtraj.errors import ScenarioError
from asvtraj.geometry.obstacles import Obstacle
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.vessel import Vessel

OBJECTIVES = ("min_control", "min_acceleration")
YAW_RATE_DEG = (-30.0, 30.0)  # the paper's yaw-rate limits, deg/s (limits.yaw_rate_deg)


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
    yaw_rate: tuple[float, float] = (math.radians(YAW_RATE_DEG[0]), math.radians(YAW_RATE_DEG[1]))
    segment_time_max: float = 35.0
    surge_accel: tuple[float, float] | None = None
    sway_accel: tuple[float, float] | None = None
    yaw_accel: tuple[float, float] | None = None


@dataclass(frozen=True)
class PlannerSettings:
    """RRT* front-end settings (``planner:``)."""

    seed: int = 0
    iterations: int | None = None  # None: until the cost settles (asvtraj.frontend.rrtstar)
    step: float | None = None  # m; None: asvtraj.frontend.rrtstar.default_step
    goal_bias: float = 0.05
    variant: str = "rrtstar"
    time_budget_s: float | None = None
    # m of clearance beyond the hull's circumscribed radius, kept everywhere; None: the
    # default margin, kept where the water allows (asvtraj.world.margins)
    margin: float | None = None
    rewire_factor: float = 2.0  # gamma over its theoretical lower bound (asvtraj.frontend.rrtstar)


# The plan's thrusts keep this share of each thruster's range (forward and reverse) for the
# tracking controller; straight running at the default cruise speed takes this share of
# the forward thrust (the rest for the plan's own turns and speed changes); and the default
# cruise speed is at most this (m/s). See docs/algorithms.md.
THRUST_RESERVE = 0.2
CRUISE_THRUST_SHARE = 0.6
CRUISE_SPEED_CAP = 1.0


@dataclass(frozen=True)
class OptimizerSettings:
    """Back-end settings (``optimizer:``). ``None`` weights: from ``cruise_speed``
    (``formulation: asvtraj``) or the calibrated defaults (``paper``); see
    :mod:`asvtraj.backend.problem`."""

    mode: str = "joint"
    model: str = "fossen"
    intervals: int = 40
    lambda_control: float | None = None
    lambda_acceleration: float | None = None
    formulation: str = "asvtraj"  # asvtraj | paper
    # m/s; None: the speed at which straight running takes CRUISE_THRUST_SHARE of the forward
    # thrust against the vessel's drag, at most CRUISE_SPEED_CAP (the loader resolves it)
    cruise_speed: float | None = None
    # Of each thruster's range, the share the plan leaves to the tracking controller; None:
    # THRUST_RESERVE with formulation asvtraj, 0 with paper (the loader resolves it)
    thrust_reserve: float | None = None
    thrust_weight: float | None = None  # asvtraj's min_acceleration; None: problem's default
    turn_cost_s: float | None = None  # asvtraj: s of time a radian of turning costs

    def cruise(self, vessel: Vessel) -> float:
        """The cruise speed (m/s): as given, or the speed at which straight running takes
        :data:`CRUISE_THRUST_SHARE` of ``vessel``'s forward thrust against its drag, at most
        :data:`CRUISE_SPEED_CAP`."""
        if self.cruise_speed is not None:
            return self.cruise_speed
        return min(CRUISE_SPEED_CAP,
                   vessel.steady_surge(CRUISE_THRUST_SHARE * 2.0 * vessel.thrust_max))

    @property
    def reserve(self) -> float:
        """The share of each thruster's range the plan leaves unused: as given, or
        :data:`THRUST_RESERVE` (formulation asvtraj) or 0 (the paper's)."""
        if self.thrust_reserve is not None:
            return self.thrust_reserve
        return THRUST_RESERVE if self.formulation == "asvtraj" else 0.0


@dataclass(frozen=True)
class Environment:
    """The water and the wind (``environment:``), in the earth frame: known to the planner
    and to the simulator alike.

    ``current``: the water's velocity over ground (m/s), as (east, north); Fossen (2011,
    Sec. 10.3) models it through the velocity relative to the water. ``wind``: a constant force
    on the hull (N), as (east, north).
    """

    current: tuple[float, float] = (0.0, 0.0)
    wind: tuple[float, float] = (0.0, 0.0)

    @property
    def calm(self) -> bool:
        return not (any(self.current) or any(self.wind))

    def holding_heading(self, sway_drag: float) -> float:
        """The heading (rad) at which a twin-thruster boat holds station over ground here: at
        rest over ground the water flows past broadside unless the hull lies along the push
        of the current's drag and the wind, P = d V_c + W (``sway_drag`` = d, N s/m, the
        sway damping at the current's speed), and it faces into P, the surge thrust ahead
        (asvtraj.backend.dynamics.station_keeping)."""
        push = (sway_drag * self.current[0] + self.wind[0],
                sway_drag * self.current[1] + self.wind[1])
        return math.atan2(-push[1], -push[0])


@dataclass(frozen=True)
class SimulationSettings:
    """The model `asvtraj simulate` sails the plan on (``simulation:``); see
    :mod:`asvtraj.simulate.experiment` for the sources of the defaults."""

    model: str = "rich"  # rich | planner
    added_mass: tuple[float, float, float] = (5.0, 5.0, 1.0)  # X_udot, Y_vdot, N_rdot
    # X_u|u|, Y_v|v|, N_r|r| of the simulated boat; None: the vessel's own (the planner's)
    quadratic_damping: tuple[float, float, float] | None = None
    thruster_time_constant: float = 0.05  # s
    dt: float = 0.01  # s, the controller's period and the integrator's step
    settle_s: float = 0.0  # s simulated after the plan's end (thrusters off)


# m of draught per m of length when neither AIS nor the scenario gives it: the proportion of
# the presets' own hulls (Kingfisher and Heron 1.35 m over 0.15 m, Otter 2.0 m over 0.19 m;
# asvtraj.scenario.vessel). Ships and ferries are slenderer (roughly 15 to 25 lengths per
# draught), so for them it errs deep: more water counts as too shallow, never less. A
# harbour tug draws nearer an eighth of its length: give it its draught.
DRAUGHT_PER_LENGTH = 0.1


@dataclass(frozen=True)
class TrafficVessel:
    """Another vessel (``traffic:`` or ``traffic_from:``), as predicted from the departure.

    ``track`` is its knots (t, x, y), t in s from the departure, in increasing time: piecewise
    linear between them, at the nearest leg's constant velocity before the first and after the
    last (a vessel at constant velocity has two knots). Its footprint is a ``length`` x
    ``width`` rectangle centred on its position, along its velocity, or along ``heading``
    (rad) while it is still (docs/scenario.md, "Traffic"; :mod:`asvtraj.scenario.tracks`).
    """

    name: str
    length: float
    width: float
    track: tuple[tuple[float, float, float], ...]
    heading: float = 0.0
    source: str = "scenario"  # where it came from: the scenario, or an AIS file and MMSI
    mmsi: int | None = None
    report_age_s: float | None = None  # AIS: how old its last report was at the departure
    sized: bool = True  # AIS: whether it sent its dimensions (else a default size)
    draught: float | None = None  # m, AIS's or the scenario's; None: from its length
    # Where the loader found its predicted footprint on obstacles ((t0, t1) s, t1 inf: from
    # t0 on) and how its track was predicted (asvtraj.scenario.grounding)
    on_obstacles: tuple[tuple[float, float], ...] = field(default=(), compare=False)
    prediction: str | None = field(default=None, compare=False)


# The default safety distance (m, hull to hull): one own-ship length of water to manoeuvre
# in, plus what the tracking controller may stray (the worst closed-loop cross-track of the
# Monte-Carlo trials, 1.03 m on the marina; docs/algorithms.md, "Traffic").
TRACKING_ALLOWANCE = 1.0


@dataclass(frozen=True)
class Fairway:
    """A narrow channel or fairway (``colregs.fairways``, COLREGs Rule 9): its outline
    (local metres, a simple polygon), its axis (rad anticlockwise from +x: the given
    ``direction_deg``, or the long axis of its minimum rotated rectangle), whether it is
    one-way (traffic in it sails along the axis only), its name in reports and where it came
    from (the scenario, or a chart's layer). What own ship keeps in it is
    :mod:`asvtraj.traffic.fairways`'."""

    name: str
    polygon: tuple[tuple[float, float], ...]
    axis: float
    one_way: bool = False
    axis_given: bool = False  # direction_deg was given (else the rectangle's long axis)
    source: str = "scenario"

    def as_dict(self) -> dict[str, object]:
        return {"name": self.name, "polygon": [list(p) for p in self.polygon],
                "direction_deg": math.degrees(self.axis), "direction_given": self.axis_given,
                "one_way": self.one_way, "source": self.source}


@dataclass(frozen=True)
class ColregsSettings:
    """``colregs:``: whether the planner keeps the COLREGs (Rules 8, 13-17) as well as each
    vessel's domain (hull to hull, at every instant): ``safety_distance`` m all round, or
    (None: ``auto``) a ship domain that grows with the vessel
    (:mod:`asvtraj.traffic.domains`); and the fairways whose starboard side own ship keeps
    (Rule 9, :mod:`asvtraj.traffic.fairways`)."""

    rules: bool = True
    safety_distance: float | None = None  # None: auto, a ship domain per vessel
    fairways: tuple[Fairway, ...] = ()  # narrow channels and fairways (Rule 9)

    @property
    def auto(self) -> bool:
        return self.safety_distance is None

    def distance(self, own_length: float) -> float:
        """The round safety distance (m) of a boat ``own_length`` m long: the given one, or
        own length + TRACKING_ALLOWANCE, the least an auto domain keeps."""
        return own_length + TRACKING_ALLOWANCE if self.safety_distance is None \
            else self.safety_distance


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Angles are radians; everything is SI."""

    name: str
    area: Box
    vessel: Vessel
    start: Pose
    goal: Pose
    obstacles: tuple[Obstacle, ...] = ()
    # The start's velocity through the water (u, v m/s, r rad/s): a moving start; and its
    # time, s from the departure (a re-plan's): the traffic's tracks are read from then.
    start_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_time: float = 0.0
    limits: Limits = Limits()
    planner: PlannerSettings = PlannerSettings()
    optimizer: OptimizerSettings = OptimizerSettings()
    objective: str = "min_control"
    waypoints: tuple[tuple[float, float], ...] | None = None
    corridors: tuple[Box, ...] | None = None
    environment: Environment = Environment()
    simulation: SimulationSettings = SimulationSettings()
    origin: LocalFrame | None = None  # WGS84 origin of the local frame (asvtraj.scenario.geo)
    traffic: tuple[TrafficVessel, ...] = ()  # other vessels, predicted from t = 0
    colregs: ColregsSettings = ColregsSettings()
    departure: str | None = None  # UTC, ISO 8601: when t = 0 is (with traffic_from)
    traffic_sources: tuple[Mapping[str, object], ...] = ()  # what each AIS file gave
    # charts_from: what the charts gave (summary.json's charts record) and their depth areas
    # ((local polygon, least depth m) for the map); None without charts.
    charts: Mapping[str, object] | None = field(default=None, compare=False)
    chart_depths: tuple[tuple[object, float], ...] = field(default=(), compare=False,
                                                           repr=False)  # (shapely, m)
    chart_land: object | None = field(default=None, compare=False, repr=False)  # shapely
    # The credits the data read (charts_from, obstacles_from) asks for, once each
    # (asvtraj.scenario.attribution); summary.json's attribution and every map's credit line.
    attribution: tuple[str, ...] = field(default=(), compare=False)
    source: str = "<memory>"
    lines: Mapping[str, int] = field(default_factory=dict, compare=False, repr=False)
    notes: tuple[str, ...] = field(default=(), compare=False)  # warnings for the user

    @property
    def moving(self) -> bool:
        """Whether the start is under way (not at rest)."""
        return any(abs(v) > 1e-9 for v in self.start_velocity)

    def line_of(self, key: str) -> int | None:
        """Line of ``key`` (``obstacles[2].radius``) in the source file, or of its parent."""
        return line_of(self.lines, key)

    def error(self, key: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` about ``key`` of this scenario's file."""
        return ScenarioError.one(self.source, key, message, self.line_of(key))

    def __reduce__(self) -> tuple[Callable[[dict[str, Any]], Scenario], tuple[dict[str, Any]]]:
        # for worker processes: the read-only line map pickles as a dict
        state = {f.name: getattr(self, f.name) for f in fields(self)}
        state["lines"] = dict(self.lines)
        return _scenario_from, (state,)


def _scenario_from(state: dict[str, Any]) -> Scenario:  # Scenario's fields by name
    return Scenario(**{**state, "lines": MappingProxyType(state["lines"])})



def line_of(lines: Mapping[str, int], key: str) -> int | None:
    """Line of ``key`` or, if YAML never saw it (a missing key), of its nearest parent."""
    while key:
        if key in lines:
            return lines[key]
        parent = re.sub(r"(\.[^.\[]+|\[\d+\])$", "", key)
        key = "" if parent == key else parent
    return lines.get("")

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
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from types import MappingProxyType

from asvtraj.errors import ScenarioError
from asvtraj.geometry.shapes import Box, Obstacle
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
    cruise_speed: float = 1.0  # m/s
    thrust_weight: float | None = None  # asvtraj's min_acceleration; None: problem's default
    turn_cost_s: float | None = None  # asvtraj: s of time a radian of turning costs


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
    origin: LocalFrame | None = None  # WGS84 origin of the local frame (asvtraj.scenario.geo)
    source: str = "<memory>"
    lines: Mapping[str, int] = field(default_factory=dict, compare=False, repr=False)
    notes: tuple[str, ...] = field(default=(), compare=False)  # warnings for the user

    def line_of(self, key: str) -> int | None:
        """Line of ``key`` (``obstacles[2].radius``) in the source file, or of its parent."""
        return line_of(self.lines, key)

    def error(self, key: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` about ``key`` of this scenario's file."""
        return ScenarioError.one(self.source, key, message, self.line_of(key))

    def __reduce__(self):  # for worker processes: the read-only line map pickles as a dict
        state = {f.name: getattr(self, f.name) for f in fields(self)}
        state["lines"] = dict(self.lines)
        return _scenario_from, (state,)


def _scenario_from(state: dict) -> Scenario:
    return Scenario(**{**state, "lines": MappingProxyType(state["lines"])})



def line_of(lines: Mapping[str, int], key: str) -> int | None:
    """Line of ``key`` or, if YAML never saw it (a missing key), of its nearest parent."""
    while key:
        if key in lines:
            return lines[key]
        parent = re.sub(r"(\.[^.\[]+|\[\d+\])$", "", key)
        key = "" if parent == key else parent
    return lines.get("")

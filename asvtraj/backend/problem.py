"""What the back-end is asked (rockit's ``Stage``: the problem, apart from its transcription).

A :class:`RouteProblem` is plain data: where the boat starts and must end, the front-end's
segments (each one corridor box, :class:`~asvtraj.frontend.stages.SegmentPlan`), the limits, the
vessel, the model, the objective and its time weight. How it becomes an NLP is
:mod:`asvtraj.backend.transcription`; how that is solved, :mod:`asvtraj.backend.solve`; in which
order and with which fallbacks, :mod:`asvtraj.backend.strategies`.

Objectives, each integrated by the trapezoid rule, in two formulations:

* ``paper`` (the paper's Sec. IV-A, kept for the reproduction):

      min_control:      integral (tau_u^2 + tau_r^2) dt + lambda_1 t_i^3 / 3 per segment
      min_acceleration: integral (u_dot^2 + v_dot^2 + r_dot^2) dt + lambda_2 t_i^3 / 3

  (integral_0^t lambda s^2 ds = lambda t^3 / 3), lambda fitted to the paper's total times. The
  time term depends on how the route is cut: two half-segments cost a quarter of one whole.
* ``asvtraj`` (the default):

      min_control:      integral (tau_u^2 + tau_r^2) dt + lambda T
      min_acceleration: integral (u_dot^2 + v_dot^2 + r_dot^2 + w (tau_u^2 + tau_r^2)) dt
                        + lambda T

      both + lambda (K integral |r| dt + c integral (F1_dot^2 + F2_dot^2) dt)

  with T the total time, so cutting a leg in two changes nothing; a radian of turning costs
  as much as K seconds (:data:`TURN_COST_S`) and the thrust rate a little
  (:data:`THRUST_RATE_COST_S`). The knob is a cruise speed
  U: in steady straight running tau_u = D(u) = Xu u + X_u|u| u^2, so a metre at speed u
  costs D(u)^2 / u (times w) and lambda / u of time, least at u = U when
  lambda = 2 U D(U) D'(U) - D(U)^2 (times w), (Xu U)^2 for linear drag, and the boat cruises
  at U where nothing else intervenes. The thrusts are bounded by the vessel's less a
  reserve (:attr:`RouteProblem.thrust_reserve`) that the tracking controller keeps. The
  small thrust term in minimum acceleration (:data:`THRUST_WEIGHT`) closes the paper's
  loophole: with accelerations alone, turning at a constant yaw rate, or running at any
  constant speed, costs nothing, so a plan may spin or wiggle for free. And the boat sails
  ahead only (surge >= 0) except on a berth leg that backs out: with time costly, braking
  astern into the goal would otherwise be cheaper than slowing down in time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.backend.layout import ConstraintFamily, TrafficTerm, Weights
from asvtraj.frontend.segments import SegmentPlan, given_segments
from asvtraj.frontend.spacetime import Schedule
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import Fairway, Limits, Pose, TrafficVessel
from asvtraj.scenario.tracks import STILL_SPEED, velocities
from asvtraj.scenario.vessel import Vessel
from asvtraj.traffic.actions import PlannedAction
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.rules import Zone

DEFAULT_INTERVALS = 40
# Time weights lambda, fitted so that paper_fixed.yaml (sequential, fossen) takes the paper's
# total times: 49.21 s (min_control) and 48.12 s (min_acceleration). Recompute with
# `python -m asvtraj.backend.calibration`; see asvtraj/backend/calibration.py.
DEFAULT_TIME_WEIGHT = {"min_control": 0.791188, "min_acceleration": 3.35627e-05}
DEFAULT_CRUISE_SPEED = 1.0  # m/s (asvtraj formulation)
# Seconds of time that a radian of turning costs (asvtraj formulation), per objective, chosen
# on 44 maps (docs/algorithms.md, "Objectives"): below, plans turn wide arcs where a pivot would do;
# above, they stop to turn. Minimum acceleration needs more: its own cost of turning on the
# spot (r_dot^2) is large against its lambda.
TURN_COST_S = {"min_control": 4.0, "min_acceleration": 10.0}
# A thrust rate of one full thrust range per second, held for a second, costs this much time
# (asvtraj formulation): negligible for any real manoeuvre, it damps the trapezoid rule's
# knot-to-knot ringing of the thrusts, which would otherwise cost nothing.
THRUST_RATE_COST_S = 1.0
# w of asvtraj's minimum acceleration, (m/s^2)^2 per N^2: the thrust of cruising at 1 m/s
# (20 N) costs as much as an acceleration of 0.1 m/s^2, a gentle one.
THRUST_WEIGHT = (0.1 / 20.0) ** 2
FORMULATIONS = ("asvtraj", "paper")

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RouteProblem:
    """Sail from ``start`` (at rest, or at ``start_velocity``) through ``segments`` in order to
    ``goal`` (at rest)."""

    start: Pose
    goal: Pose
    segments: tuple[SegmentPlan, ...]
    area: Box
    limits: Limits
    vessel: Vessel
    model: str = "fossen"
    objective: str = "min_control"
    time_weight: float | None = None  # None: from the cruise speed (asvtraj), or calibrated
    intervals: int = DEFAULT_INTERVALS  # per segment, where the segment does not say
    formulation: str = "paper"
    cruise_speed: float = DEFAULT_CRUISE_SPEED
    # The share of each thruster's range the plan leaves to the tracking controller: the
    # NLP's thrust bounds are the vessel's times (1 - reserve).
    thrust_reserve: float = 0.0
    thrust_weight: float = THRUST_WEIGHT
    turn_cost_s: float | None = None  # asvtraj: s of time a radian of turning costs
    route: Array | None = None  # the polyline the segments follow; None: through their ends
    # A current (m/s) and a wind (N), east and north, the planner knows of; None: calm water.
    # u and v are then through the water (asvtraj.backend.dynamics.state_derivative).
    environment: tuple[float, float, float, float] | None = None
    # Other vessels: own hull keeps out of each one's domain (``domains``, one a vessel; none:
    # ``safety_distance`` m all round, hull to hull) at every knot's time, with an allowance
    # for between knots (asvtraj.backend.families); ``schedule`` is the front-end's timing of
    # the route, for the initial guess.
    traffic: tuple[TrafficVessel, ...] = ()
    safety_distance: float = 0.0
    domains: tuple[ShipDomain, ...] = ()
    schedule: Schedule | None = None
    # The COLREGs zones the schedule kept out of: the NLP holds the side it kept
    # (asvtraj.backend.colregs); and its readily apparent alterations (Rule 8), whose heading
    # the NLP holds (asvtraj.traffic.actions).
    zones: tuple[Zone, ...] = ()
    actions: tuple[PlannedAction, ...] = ()
    # Constraint families beyond the built-in ones (asvtraj.backend.families), e.g. a user's
    # own: each adds its rows to every NLP of this problem.
    extra_constraints: tuple[ConstraintFamily, ...] = ()
    # A moving start: the velocity through the water (u, v, r) and (None: those that hold it
    # steady) the thrusts at the first knot; and its time, s from the departure (a re-plan).
    start_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_thrust: tuple[float, float] | None = None
    start_time: float = 0.0
    # A re-plan: the COLREGs rows of every zone at every knot, and every vessel's clearance
    # at every knot, their numbers parameters, so that re-plans share one NLP.
    replanning: bool = False
    # Narrow channels and fairways (Rule 9): knots guessed in one's starboard half are held
    # there (asvtraj.backend.colregs.window_fairways).
    fairways: tuple[Fairway, ...] = ()

    @staticmethod
    def through(points: ArrayLike, corridors: Sequence[Box], *, area: Box,
                start_heading: float, goal_heading: float, limits: Limits, vessel: Vessel,
                **options: Any) -> RouteProblem:  # RouteProblem's own fields, checked there
        """The problem of sailing the polyline ``points`` ((S + 1, 2)), one corridor per leg,
        every point fixed (the paper's waypoints)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return RouteProblem(start=Pose(float(p[0, 0]), float(p[0, 1]), start_heading),
                            goal=Pose(float(p[-1, 0]), float(p[-1, 1]), goal_heading),
                            segments=given_segments(p, tuple(corridors)), area=area,
                            limits=limits, vessel=vessel, **options)

    @property
    def moving(self) -> bool:
        """Whether the start is under way."""
        return any(abs(v) > 1e-9 for v in self.start_velocity)

    @property
    def count(self) -> int:
        """The number of segments."""
        return len(self.segments)

    @property
    def points(self) -> Array:
        """(S + 1, 2): the start, then where each segment ends on the route."""
        return np.vstack([self.start.xy, *[s.end for s in self.segments]])

    @property
    def corridors(self) -> tuple[Box, ...]:
        return tuple(s.corridor for s in self.segments)

    @property
    def path(self) -> Array:
        """(M, 2) the polyline the segments follow, start to goal."""
        return self.points if self.route is None else np.asarray(self.route, dtype=float)

    def intervals_of(self, s: int) -> int:
        n = self.segments[s].intervals
        return self.intervals if n is None else n

    @property
    def weight(self) -> float:
        """The time weight lambda (see the module docstring)."""
        if self.time_weight is not None:
            return self.time_weight
        if self.formulation == "paper":
            return DEFAULT_TIME_WEIGHT[self.objective]
        # Straight running at u costs, per metre, D(u)^2 / u of effort and lambda / u of time
        # (D the surge drag); least at u = U when lambda = 2 U D D' - D^2, at U: (Xu U)^2 for
        # linear drag (see the module docstring).
        u = self.cruise_speed
        drag = self.vessel.surge_drag(u)
        slope = self.vessel.damping[0] + 2.0 * self.vessel.quadratic_damping[0] * u
        steady = 2.0 * u * drag * slope - drag * drag if self.vessel.quadratic_damping[0] \
            else (self.vessel.damping[0] * u) ** 2
        return steady if self.objective == "min_control" else self.thrust_weight * steady

    @property
    def weights(self) -> Weights:
        """The objective's numbers as the NLP takes them (asvtraj.backend.costs)."""
        if self.formulation == "paper":
            return Weights(self.weight)
        return Weights(self.weight, self.thrust_weight if self.objective ==
                       "min_acceleration" else 0.0, self.turn_s, self.thrust_rate_s,
                       self.weight * self.time_scale)

    @property
    def thrust_bounds(self) -> tuple[float, float]:
        """The thrust range (N, per thruster) the plan may use: the vessel's, less the
        reserve (:attr:`thrust_reserve`) at both ends."""
        keep = 1.0 - self.thrust_reserve
        return self.vessel.thrust_min * keep, self.vessel.thrust_max * keep

    @property
    def turn_s(self) -> float:
        """Seconds of time that a radian of turning costs (asvtraj; :data:`TURN_COST_S`)."""
        return TURN_COST_S[self.objective] if self.turn_cost_s is None else self.turn_cost_s

    @property
    def thrust_rate_s(self) -> float:
        """Seconds of time that 1 (N/s)^2 s of thrust rate costs (asvtraj;
        :data:`THRUST_RATE_COST_S`)."""
        span = self.vessel.thrust_max - self.vessel.thrust_min
        return THRUST_RATE_COST_S / (span * span)

    @property
    def time_scale(self) -> float:
        """About how long (s) the route takes at the cruise speed: with lambda, the scale of
        the objective (asvtraj)."""
        path = self.path
        length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        return max(length / max(min(self.cruise_speed, self.limits.surge[1]), 1e-3), 1.0)

    @property
    def own_speed_max(self) -> float:
        """The fastest own ship moves over ground (m/s): the speed limit or what full thrust
        holds, the lesser, plus the current's speed."""
        v = self.vessel
        env = self.environment or (0.0, 0.0, 0.0, 0.0)
        through = min(max(abs(a) for a in self.limits.surge), v.steady_surge_max)
        return math.hypot(through, max(abs(a) for a in self.limits.sway)) + \
            math.hypot(env[0], env[1])

    @property
    def traffic_terms(self) -> tuple[TrafficTerm, ...]:
        """Each vessel as the NLP holds it: its domain's inner rectangle
        (:meth:`~asvtraj.traffic.domains.ShipDomain.inner`; a round domain's is the L x W
        footprint) covered by the stadium around its centre line's middle A - B / 2, A and B
        its half length and half width (radius hypot(B / 2, B) = 1.12 B: 0.12 B beyond the
        sides, 0.62 B beyond the ends; one smooth row per knot), own hull by its
        circumscribed circle, the reach the domain's least distance beyond."""
        own = self.vessel.circumscribed_radius
        domains = self.domains or tuple(ShipDomain.round(self.safety_distance)
                                        for _ in self.traffic)
        if len(domains) != len(self.traffic):
            raise ValueError(f"RouteProblem has {len(domains)} domains for "
                             f"{len(self.traffic)} vessels: replace both together")
        out = []
        for v, dom in zip(self.traffic, domains, strict=True):
            x0, x1, y0, y1 = dom.inner(v.length, v.width)
            a, b = 0.5 * (x1 - x0), 0.5 * (y1 - y0)
            half = max(a - 0.5 * b, 0.0)
            radius = math.hypot(a - half, b)
            offset = (0.5 * (x0 + x1), 0.5 * (y0 + y1))
            if len(v.track) == 2:  # constant velocity: the numbers are the NLP's parameters
                out.append(TrafficTerm((), (), half, own + radius + dom.least, 0.0, offset,
                                       parametric=True))
                continue
            times = [k[0] for k in v.track]
            directions = []
            for i in range(len(times) - 1):
                w = velocities(v, [0.5 * (times[i] + times[i + 1])])[0]
                angle = math.atan2(w[1], w[0]) if math.hypot(*w) >= STILL_SPEED else v.heading
                directions.append((math.cos(angle), math.sin(angle)))
            fastest = max(math.hypot(*w) for w in velocities(v, times))
            out.append(TrafficTerm(tuple((float(t), float(x), float(y)) for t, x, y in v.track),
                                   tuple(directions), half, own + radius + dom.least,
                                   float(fastest), offset))
        return tuple(out)

    @property
    def traffic_values(self) -> tuple[tuple[float, ...], ...]:
        """Each vessel's numbers for a parametric traffic term (a vessel at constant
        velocity): its first track point (x0, y0 at t0), its velocity, the cosine and sine
        of its heading (its velocity's, or ``heading`` while still) and its speed; () for a
        vessel on a timed track."""
        out: list[tuple[float, ...]] = []
        for v in self.traffic:
            if len(v.track) != 2:
                out.append(())
                continue
            (t0, x0, y0), (t1, x1, y1) = v.track
            vx, vy = (x1 - x0) / (t1 - t0), (y1 - y0) / (t1 - t0)
            speed = math.hypot(vx, vy)
            angle = math.atan2(vy, vx) if speed >= STILL_SPEED else v.heading
            out.append((float(x0), float(y0), float(t0), float(vx), float(vy),
                        math.cos(angle), math.sin(angle), float(speed)))
        return tuple(out)

    @property
    def time_term(self) -> str:
        """The time term's form, as summary.json records it."""
        return "lambda t_i^3 / 3 per segment" if self.formulation == "paper" \
            else "lambda T (total time)"

"""The front-end's traffic stage: a route and a timing clear of every other vessel.

With traffic, the static route the RRT* found is first tried as it stands, sailed at the
cruise speed from t = 0: each vessel's encounter is classified against that nominal passage
(:mod:`asvtraj.traffic.encounters`), and if no move of it comes within the safety distance
of a predicted hull, nor into a COLREGs zone (:mod:`asvtraj.traffic.rules`), it is kept with
that timing. Otherwise simple passages are tried, the route at another speed or with one
sidestep (:mod:`asvtraj.frontend.sidesteps`), and if none is free the search in space and
time (:mod:`asvtraj.frontend.spacetime`) finds a route and a timing from the same start to
the same goal. When it finds none that keeps the
rules, it plans for safety alone and says which rule that breaks; when it finds none that is
safe, the run ends ``traffic_conflict``, naming the vessel and the time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from asvtraj.errors import PlanningFailed, Status
from asvtraj.frontend.sidesteps import first_free
from asvtraj.frontend.spacetime import (
    Schedule,
    TrafficSpace,
    plan_timed,
    speed_choices,
)
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import Scenario
from asvtraj.traffic.encounters import Encounter, classify
from asvtraj.traffic.rules import Zone, zones
from asvtraj.world.space import DiscSpace

Array = NDArray[np.float64]
NOMINAL_DT = 0.25  # s between the samples of the nominal passage the encounters are judged on
ITERATIONS = 3000  # the search in space and time's budget of samples (per attempt)


@dataclass(frozen=True)
class TrafficPlan:
    """What the traffic stage decided: the route's ``schedule`` (None when the scenario has no
    traffic), each vessel's ``encounters`` (at t = 0, against the nominal passage), the zones
    the schedule keeps out of, whether the search was needed, and a note when no compliant
    plan existed (which rule the safe plan breaks)."""

    schedule: Schedule | None
    encounters: tuple[Encounter, ...] = ()
    zones: tuple[Zone, ...] = ()
    searched: bool = False
    iterations: int = 0
    note: str | None = None
    safety_distance: float = 0.0
    clearance: float = 0.0  # what the search kept from a footprint: the disc + the distance
    nominal_route: Array | None = None  # the static route (what own ship sails with no traffic)

    def as_dict(self) -> dict[str, object]:
        return {"searched": self.searched, "iterations": self.iterations, "note": self.note,
                "clearance_kept_by_search_m": self.clearance,
                "schedule": None if self.schedule is None else self.schedule.as_dict()}


def nominal_passage(route: Array, cruise: float, t0: float = 0.0) -> tuple[Array, Array]:
    """Times ((N,) s) and positions ((N, 2)) of own ship sailing ``route`` at ``cruise``
    from ``t0``, every :data:`NOMINAL_DT`."""
    cum = arc_lengths(route)
    total = float(cum[-1]) / cruise
    t = np.append(np.arange(0.0, total, NOMINAL_DT), total)
    s = t * cruise
    xy = np.column_stack([np.interp(s, cum, route[:, 0]), np.interp(s, cum, route[:, 1])])
    return t + t0, xy


def plan_traffic(scenario: Scenario, space: DiscSpace, route: Array, t0: float,
                 cruise: float, step: float,
                 rng: np.random.Generator | None) -> TrafficPlan:
    """The traffic stage for the static ``route`` ((K, 2), from where the search starts to
    where it ends) that own ship begins at ``t0`` s (after a berth leg); see the module
    docstring. Without ``rng`` (given waypoints, which the route must keep) nothing is
    searched: the encounters are classified and the back-end holds the distance. Raises
    :class:`PlanningFailed` (``traffic_conflict``)."""
    vessels = scenario.traffic
    if not vessels:
        return TrafficPlan(None)
    own = scenario.vessel
    distance = scenario.colregs.distance(own.length)
    t, xy = nominal_passage(route, cruise, t0)
    heading = math.atan2(*(route[1] - route[0])[::-1])
    encounters = tuple(classify(v, t, xy, heading, distance, own.length) for v in vessels)
    ruled = tuple(z for e, v in zip(encounters, vessels, strict=True)
                  for z in zones(e, v, distance, route, until=e.tcpa_s)) \
        if scenario.colregs.rules else ()
    clearance = space.radius + distance
    top = min(own.steady_surge(2.0 * own.thrust_max * 0.8), scenario.limits.surge[1])
    speeds = speed_choices(cruise, top)
    nominal = Schedule(route, t0 + arc_lengths(route) / cruise)
    attempts = [(ruled, None)] + ([((), "no plan keeps the COLREGs here")] if ruled else [])
    conflict: tuple[str, float] | None = None
    for kept, note in attempts:
        traffic = TrafficSpace(vessels, clearance, kept)
        if rng is None or traffic.schedule_conflict(nominal) is None:
            return TrafficPlan(nominal, encounters, kept, False, 0, note, distance, clearance,
                               route)
        simple, checked = first_free(route, t0, speeds, cruise, space, traffic,
                                     own.surge_drag)
        if simple is not None:
            return TrafficPlan(simple, encounters, kept, True, checked, note, distance,
                               clearance, route)
        found = plan_timed(space, traffic, route[0], route[-1], speeds, cruise, rng, step,
                           iterations=ITERATIONS, t0=t0, drag=own.surge_drag)
        if found.status.ok:
            return TrafficPlan(found.schedule, encounters, kept, True, found.iterations, note,
                               distance, clearance, route)
        conflict = found.conflict or conflict
    who, when = conflict if conflict is not None else ("a vessel", math.nan)
    raise PlanningFailed(Status.TRAFFIC_CONFLICT, (
        f"no route and timing keeps {distance:.2f} m (hull to hull) from every vessel: the "
        f"search in space and time was most often blocked by {who} at t = {when:.1f} s. "
        "Lower colregs.safety_distance, move the start or the goal, or change the departure."),
        blocked=conflict)

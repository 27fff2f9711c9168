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
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.errors import PlanningFailed, Status
from asvtraj.frontend.sidesteps import first_free, sidestepped, slowed_free
from asvtraj.frontend.spacetime import (
    Schedule,
    TrafficSpace,
    plan_timed,
    speed_choices,
)
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import Scenario, TrafficVessel
from asvtraj.traffic.actions import PlannedAction, planned_actions
from asvtraj.traffic.domains import ShipDomain, nominal_domain
from asvtraj.traffic.encounters import Encounter, classify
from asvtraj.traffic.fairways import fairway_role, frames, in_fairway
from asvtraj.traffic.rulebook import RULES
from asvtraj.traffic.rules import Rulebook, Zone, zones
from asvtraj.world.collision import World
from asvtraj.world.margins import DEFAULT_MARGIN
from asvtraj.world.space import DiscSpace, safety_radius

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
    domains: tuple[ShipDomain, ...] = ()  # each vessel's (asvtraj.traffic.domains)
    clearance: float = 0.0  # what the search kept from a footprint abeam: the disc + domain
    nominal_route: Array | None = None  # the static route (what own ship sails with no traffic)
    # The schedule's readily apparent alterations (Rule 8), and, for a vessel own ship gives
    # way to that has none, why (asvtraj.traffic.actions).
    actions: tuple[PlannedAction, ...] = ()
    no_action: tuple[tuple[str, str], ...] = ()

    def with_actions(self, vessels: tuple[TrafficVessel, ...], space: DiscSpace,
                     rules: Rulebook, cruise: float) -> TrafficPlan:
        """This plan with its schedule's apparent actions found (see :attr:`actions`)."""
        if self.schedule is None or self.nominal_route is None:
            return self
        found = planned_actions(self.schedule.points, self.schedule.times,
                                self.nominal_route, vessels, self.encounters, rules, cruise)
        named = {a.vessel for a in found}
        why = _why_no_action(self.nominal_route, space, self.clearance) or (
            "no readily apparent alteration (30 deg, or half speed) was free of the other "
            "vessels here" if self.searched else "the vessel passes clear without one")
        missing = tuple((v.name, why) for v, e in zip(vessels, self.encounters, strict=True)
                        if rules[e.kind].own_ship_acts and v.name not in named)
        return replace(self, actions=found, no_action=missing)

    @property
    def safety_distance(self) -> float:
        """The least hull-to-hull distance kept from any vessel (m)."""
        return min((d.least for d in self.domains), default=0.0)

    def as_dict(self) -> dict[str, object]:
        return {"searched": self.searched, "iterations": self.iterations, "note": self.note,
                "clearance_kept_by_search_m": self.clearance,
                "schedule": None if self.schedule is None else self.schedule.as_dict()}


def _why_no_action(route: Array, space: DiscSpace, clearance: float) -> str | None:
    """Why a passage holds no readily apparent alteration: the water leaves no room for one
    (a sidestep of the search's clearance with 34 deg ramps, either side, meets the static
    world all along the route: a channel), or None (the vessel needed none larger)."""
    length = float(arc_lengths(route)[-1])
    for share in np.linspace(0.2, 0.8, 4):
        stretch = (share * length, share * length)
        for sign in (1.0, -1.0):
            path = sidestepped(route, stretch, sign * clearance)
            if path is not None and all(space.segment_free(a, b)
                                        for a, b in zip(path[:-1], path[1:], strict=True)):
                return None
    return "the water leaves no room for an alteration of 30 deg (a channel)"


def nominal_passage(route: Array, cruise: float, t0: float = 0.0) -> tuple[Array, Array]:
    """Times ((N,) s) and positions ((N, 2)) of own ship sailing ``route`` at ``cruise``
    from ``t0``, every :data:`NOMINAL_DT`."""
    cum = arc_lengths(route)
    total = float(cum[-1]) / cruise
    t = np.append(np.arange(0.0, total, NOMINAL_DT), total)
    s = t * cruise
    xy = np.column_stack([np.interp(s, cum, route[:, 0]), np.interp(s, cum, route[:, 1])])
    return t + t0, xy


def encounters_before_planning(scenario: Scenario, world: World
                               ) -> tuple[str, tuple[Encounter, ...]] | None:
    """Each vessel's encounter as :func:`plan_traffic` classifies it, where own ship's route
    is known before planning: the given waypoints (exactly the front-end's), or the straight
    line to the goal where the hull's circumscribed disc (and the default margin) passes
    along it clear of every obstacle (what the RRT* then finds, up to a berth or a final
    approach leg). ``(what the route was, the encounters)``; None where it is not known."""
    if not scenario.traffic:
        return None
    v = scenario.vessel
    start, goal = np.array(scenario.start.xy), np.array(scenario.goal.xy)
    if scenario.waypoints is not None:
        route = np.vstack([start, np.array(scenario.waypoints).reshape(-1, 2), goal])
        basis = "on the given waypoints"
    elif world.capsule_free(start, goal, safety_radius(v, DEFAULT_MARGIN)):
        route, basis = np.vstack([start, goal]), "if sailed straight to the goal"
    else:
        return None
    cruise = max(min(scenario.optimizer.cruise(v), scenario.limits.surge[1]), 1e-3)
    t, xy = nominal_passage(route, cruise)
    heading = math.atan2(*(route[1] - route[0])[::-1])
    return basis, by_fairways(scenario, tuple(
        classify(u, t, xy, heading, nominal_domain(scenario.colregs, v, u, t, xy).least,
                 v.length) for u in scenario.traffic), t, xy)


def by_fairways(scenario: Scenario, encounters: tuple[Encounter, ...], t: Array, xy: Array,
                at: float = 0.0) -> tuple[Encounter, ...]:
    """The encounters with Rule 9(b)'s roles, own ship sailing the nominal passage ``t``,
    ``xy``: own ship keeps out of the way of a larger vessel in a fairway
    (:func:`asvtraj.traffic.fairways.fairway_role`); as they were without fairways or with
    ``colregs.rules: false``."""
    if not scenario.colregs.fairways or not scenario.colregs.rules:
        return encounters
    found = frames(scenario.colregs.fairways)
    out = []
    for v, e in zip(scenario.traffic, encounters, strict=True):
        k = min(int(np.searchsorted(t, e.tcpa_s)), len(t) - 2)  # own course at the CPA
        course = math.atan2(xy[k + 1, 1] - xy[k, 1], xy[k + 1, 0] - xy[k, 0])
        out.append(fairway_role(e, in_fairway(v, scenario.vessel.length, e, found, course,
                                              at)))
    return tuple(out)


def plan_traffic(scenario: Scenario, space: DiscSpace, route: Array, t0: float,
                 cruise: float, step: float, rng: np.random.Generator | None,
                 rules: Rulebook = RULES) -> TrafficPlan:
    """The traffic stage for the static ``route`` ((K, 2), from where the search starts to
    where it ends) that own ship begins at ``t0`` s (after a berth leg); see the module
    docstring. Without ``rng`` (given waypoints, which the route must keep) nothing is
    searched: the encounters are classified and the back-end holds the distance. Raises
    :class:`PlanningFailed` (``traffic_conflict``)."""
    vessels = scenario.traffic
    if not vessels:
        return TrafficPlan(None)
    own = scenario.vessel
    t, xy = nominal_passage(route, cruise, t0)
    heading = math.atan2(*(route[1] - route[0])[::-1])
    domains = tuple(nominal_domain(scenario.colregs, own, v, t, xy) for v in vessels)
    encounters = tuple(classify(v, t, xy, heading, d.least, own.length, scenario.start_time)
                       for v, d in zip(vessels, domains, strict=True))
    encounters = by_fairways(scenario, encounters, t, xy, scenario.start_time)
    ruled = tuple(z for e, v, d in zip(encounters, vessels, domains, strict=True)
                  for z in zones(rules[e.kind], e, v, d, route, until=e.tcpa_s)) \
        if scenario.colregs.rules else ()
    top = min(own.steady_surge(2.0 * own.thrust_max * 0.8), scenario.limits.surge[1])
    speeds = speed_choices(cruise, top)
    nominal = Schedule(route, t0 + arc_lengths(route) / cruise)
    attempts = [(ruled, None)] + ([((), "no plan keeps the COLREGs here")] if ruled else [])
    conflict: tuple[str, float] | None = None
    for kept, note in attempts:
        traffic = TrafficSpace(vessels, space.radius, kept, domains)
        clearance = traffic.clearance
        if rng is None or traffic.schedule_conflict(nominal) is None:
            return TrafficPlan(nominal, encounters, kept, False, 0, note, domains, clearance,
                               route).with_actions(vessels, space, rules, cruise)
        simple, checked = first_free(route, t0, speeds, cruise, space, traffic,
                                     own.surge_drag)
        if simple is not None:
            return TrafficPlan(simple, encounters, kept, True, checked, note, domains,
                               clearance, route).with_actions(vessels, space, rules, cruise)
        found = plan_timed(space, traffic, route[0], route[-1], speeds, cruise, rng, step,
                           iterations=ITERATIONS, t0=t0, drag=own.surge_drag)
        if found.status.ok and found.schedule is not None:
            # The search's route, slowed readily apparently where that is free (Rule 8)
            # rather than at the search's own gentler pace.
            schedule = slowed_free(found.schedule.points, t0, cruise, space, traffic,
                                   own.surge_drag) or found.schedule
            plan = TrafficPlan(schedule, encounters, kept, True, found.iterations, note,
                               domains, clearance, route)
            return plan.with_actions(vessels, space, rules, cruise)
        conflict = found.conflict or conflict
    who, when = conflict if conflict is not None else ("a vessel", math.nan)
    kept_m = (f"{domains[0].least:.2f} m (hull to hull)" if not scenario.colregs.auto else
              "its domain (colregs.safety_distance: auto)")
    raise PlanningFailed(Status.TRAFFIC_CONFLICT, (
        f"no route and timing keeps {kept_m} from every vessel: the "
        f"search in space and time was most often blocked by {who} at t = {when:.1f} s. "
        "Lower colregs.safety_distance, move the start or the goal, or change the departure."),
        blocked=conflict)

"""Rule 8 and Rule 16: the action own ship takes to keep out of a vessel's way, readily
apparent (Woerner et al. 2018: a course change of at least :data:`APPARENT_COURSE_DEG`, or
slowing to :data:`APPARENT_SPEED` of the speed it made or less, once under way), early (begun
while the vessel is still at least :func:`early_range` away: three times its domain's largest
distance and both half lengths; or within :data:`EARLY_START_S` of the departure for a
vessel already nearer) and one alteration rather than a succession of small ones.

**As planned** (:func:`planned_actions`): the front-end's timing (its schedule) is a route of
straight legs; for each vessel own ship must keep out of the way of (its rule's
``own_ship_acts``: head-on, giving way, overtaking), the first leg begun before the closest
approach whose course differs from own ship's nominal route by at least the apparent angle is
its action. The back-end then holds the heading at the knot in the middle of that leg at least
that far to that side (:func:`asvtraj.backend.colregs.window_actions`), or a slowing's
surge wherever the boat is on most of its stretch (:mod:`asvtraj.backend.families`,
*apparent slowing*), so the optimiser cannot smooth the alteration away into a series of
small ones.

**As sailed** (:class:`SailedAction`, from :func:`asvtraj.traffic.rules.judge`'s verdict):
when the alteration began, how large it was in course and speed, whether it was apparent
and early, and, where it was not, why (the water held the passage to a channel, or the
vessel needed no larger one to keep its domain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from asvtraj.geometry.shapes import wrap_angle
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import positions
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.encounters import Encounter
from asvtraj.traffic.rules import (
    APPARENT_COURSE_DEG,
    APPARENT_SPEED,
    Rulebook,
    Verdict,
    nearest_leg,
)

Array = NDArray[np.float64]
HELD_DEG = APPARENT_COURSE_DEG + 1.0  # the back-end holds the heading this far round
SPEED_HELD = 0.03  # and a slowing this much (of the cruise speed) below the apparent share
EARLY_DOMAINS = 3.0  # the action begins before the vessel is within this many of its domain
# s: a vessel already within that range at the departure is acted for early if the action
# begins this soon after it
EARLY_START_S = 10.0
LEG_LEAST = 1.0  # m: a schedule's leg shorter than this is no action of its own


@dataclass(frozen=True)
class PlannedAction:
    """The alteration the schedule makes for ``vessel``: the leg from ``start`` to ``end``
    (m), begun at ``t`` s, either a course ``change_deg`` from the nominal route's ``course``
    (rad) to starboard (``side`` -1) or port (+1), or (``speed`` not None, m/s) a slowing to
    that speed (``side`` 0; from ``start`` to ``end`` over the schedule's slow legs in a
    row)."""

    vessel: str
    start: tuple[float, float]
    end: tuple[float, float]
    t: float
    course: float
    side: int
    change_deg: float
    speed: float | None = None

    @property
    def middle(self) -> tuple[float, float]:
        return (0.5 * (self.start[0] + self.end[0]), 0.5 * (self.start[1] + self.end[1]))


def early_range(domain: ShipDomain, own_length: float, vessel: TrafficVessel) -> float:
    """m, centre to centre: the range within which an action is late, :data:`EARLY_DOMAINS`
    of the vessel's largest domain distance and both half lengths."""
    largest = max(domain.ahead, domain.astern, domain.starboard, domain.port)
    return EARLY_DOMAINS * largest + 0.5 * (own_length + vessel.length)


def planned_actions(points: Array, times: Array, nominal_route: Array,
                    vessels: tuple[TrafficVessel, ...], encounters: tuple[Encounter, ...],
                    rules: Rulebook, cruise: float) -> tuple[PlannedAction, ...]:
    """Each give-way vessel's action in the schedule ``points`` ((N, 2)) passed at ``times``
    ((N,) s), against own ship's ``nominal_route`` sailed at ``cruise`` (see the module
    docstring): the first leg before the vessel's closest approach that turns away from the
    route by the apparent angle, or slows to the apparent share of the cruise speed; a vessel
    whose schedule makes neither has none."""
    p = np.asarray(points, dtype=float)
    out = []
    for v, e in zip(vessels, encounters, strict=True):
        if not rules[e.kind].own_ship_acts:
            continue
        for i in range(len(p) - 1):
            if times[i] > e.tcpa_s:
                break
            d = p[i + 1] - p[i]
            length = float(np.hypot(*d))
            if length < LEG_LEAST:
                continue  # (a vertex's few centimetres, not an alteration of its own)
            _, _, leg, _ = nearest_leg(p[i:i + 1], nominal_route)
            course = math.atan2(leg[0, 1], leg[0, 0])
            change = float(wrap_angle(math.atan2(d[1], d[0]) - course))
            ends = ((float(p[i, 0]), float(p[i, 1])), (float(p[i + 1, 0]), float(p[i + 1, 1])))
            speed = length / max(float(times[i + 1] - times[i]), 1e-9)
            if abs(math.degrees(change)) >= HELD_DEG:
                out.append(PlannedAction(v.name, *ends, float(times[i]), course,
                                         1 if change > 0 else -1, abs(math.degrees(change))))
                break
            slow = (APPARENT_SPEED - SPEED_HELD) * cruise
            if speed <= slow:  # the slowing: this leg and the slow ones that follow it
                j = i + 1
                while j < len(p) - 1 and float(np.hypot(*(p[j + 1] - p[j]))) <= \
                        slow * max(float(times[j + 1] - times[j]), 1e-9):
                    j += 1
                out.append(PlannedAction(v.name, ends[0], (float(p[j, 0]), float(p[j, 1])),
                                         float(times[i]), course, 0,
                                         abs(math.degrees(change)), speed))
                break
    return tuple(out)


@dataclass(frozen=True)
class SailedAction:
    """``summary.json`` ``traffic[i].action``: the alteration own ship sailed for a vessel it
    had to keep out of the way of."""

    t: float | None  # s: when the alteration began (None: none began)
    course_change_deg: float
    speed_change: float  # the average speed to the closest approach as a share, less one
    slowest_speed_share: float  # the deepest slowing: the least speed over the fastest before
    apparent: bool
    range_m: float | None  # centre to centre, when it began
    early: bool
    note: str | None  # why it was not apparent or early, where it was not

    def as_dict(self) -> dict[str, object]:
        return {"t": self.t, "course_change_deg": self.course_change_deg,
                "speed_change": self.speed_change,
                "slowest_speed_share": self.slowest_speed_share, "apparent": self.apparent,
                "range_m": self.range_m, "early": self.early, "note": self.note}


def sailed_action(vessel: TrafficVessel, domain: ShipDomain, own_length: float,
                  t: Array, xy: Array, cpa_time: float, verdict: Verdict, planned: bool,
                  why: str | None) -> SailedAction:
    """The action as sailed (the verdict's numbers) and whether it was early; ``planned``:
    the schedule held an apparent alteration for the vessel; ``why``: the front-end's reason
    where it held none."""
    apparent = verdict.apparent
    lead_s = verdict.action_lead_s
    began = None if lead_s is None else cpa_time - lead_s
    rng = None
    if began is not None:
        k = int(np.argmin(np.abs(t - began)))
        rng = float(np.hypot(*(positions(vessel, t[k:k + 1])[0] - xy[k])))
    early = rng is not None and began is not None and (
        rng >= early_range(domain, own_length, vessel) or began - t[0] <= EARLY_START_S)
    note = None
    if not apparent:
        note = why or ("the back-end's plan smoothed the alteration below 30 deg"
                       if planned else "no apparent alteration was needed to keep the domain")
    elif not early:
        note = (f"begun at {rng:.1f} m, within {early_range(domain, own_length, vessel):.1f} m"
                if rng is not None else "no alteration began")
    return SailedAction(began, verdict.course_change_deg, verdict.speed_change,
                        verdict.slowest_share, apparent, rng, early, note)

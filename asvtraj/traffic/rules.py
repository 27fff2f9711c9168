"""The COLREGs as a planner can hold them, and as a plan is judged by them: the machinery
(:class:`Rule`, :class:`Zone`, :func:`judge`); the rules themselves are records, one per
encounter, in :mod:`asvtraj.traffic.rulebook`, and their rows in the NLP half-planes of
:mod:`asvtraj.traffic.sides`.

**While planning** (:class:`Zone`), a rule is water own ship must keep out of, moving with
the vessel (Rules 14 and 15) or with own ship's nominal route (Rule 17(c)):

* head-on (Rule 14: pass port to port): the vessel's starboard side, from a safety distance
  abaft its stern to one ahead of its bow, out to any distance: own ship passes it on its
  port side, having altered to starboard;
* crossing, give way (Rule 15: do not cross ahead): the water ahead of the vessel's bow,
  its way until the closest approach and :data:`BOW_TIME_S` beyond, or three safety
  distances (the more): all of its track own ship could cross ahead of it; as wide as its beam
  and a safety distance either side: own ship crosses astern, or waits;
* crossing, stand-on (Rule 17(c): no turn to port for a vessel on own port side): more than
  :data:`PORT_TOLERANCE` to port of own ship's nominal route, until the vessel is past (has
  crossed the route, its stern a safety distance beyond it), however late own ship is.

**Judging a plan** (:func:`judge`), on the dense trajectory: the side each vessel passed on
(where it lay from own ship at the closest approach), whether own ship crossed ahead of a
give-way vessel, whether it turned to port for a stand-on one, and for Rule 8 (action early
and large enough to be readily apparent) the largest course and speed change the vessel
caused against the nominal route, and how long before the closest approach it began.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.shapes import wrap_angle
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import positions
from asvtraj.traffic.clearance import in_vessel_frame
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.encounters import Encounter, EncounterKind

if TYPE_CHECKING:
    from asvtraj.traffic.sides import RuleRow

Array = NDArray[np.float64]
BOW_TIME_S = 20.0  # s of a give-way vessel's way, beyond the CPA, that own ship does not cross
PORT_TOLERANCE = 1.0  # m to port of the nominal route that counts as a turn to port
APPARENT_COURSE_DEG = 30.0  # Rule 8: a course change this large is readily apparent
APPARENT_SPEED = 0.5  # Rule 8: so is slowing to half the speed (or less)
FAR = 1.0e6  # m: "out to any distance"


def nearest_leg(points: Array, route: ArrayLike) -> tuple[NDArray[np.intp], Array, Array,
                                                         Array]:
    """For each of ``points`` ((N, 2)), the nearest leg ``k`` of the polyline ``route``, the
    distance to it, the leg's vector ``d[k]`` and the point relative to the leg's start."""
    r = np.asarray(route, dtype=float).reshape(-1, 2)
    a, d = r[:-1], np.diff(r, axis=0)
    denom = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
    rel = points[:, None, :] - a[None, :, :]
    w = np.clip(np.einsum("nij,ij->ni", rel, d) / denom, 0.0, 1.0)
    gap = np.linalg.norm(rel - w[..., None] * d[None], axis=2)
    k = np.argmin(gap, axis=1)
    rows = np.arange(len(points))
    return k, gap[rows, k], d[k], rel[rows, k]


def signed_offsets(points: ArrayLike, route: ArrayLike) -> Array:
    """(N,) m: each point's offset from the polyline ``route`` ((M, 2)), square to its
    nearest leg (to that leg's line, so a point on past the route's end, on its last leg's
    line, is on the route), positive to its left (port, sailing along it); what the
    back-end's stand-on rows hold (:mod:`asvtraj.backend.colregs`)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    _, _, d, rel = nearest_leg(p, route)
    cross = d[:, 0] * rel[:, 1] - d[:, 1] * rel[:, 0]
    offsets: Array = cross / np.maximum(np.linalg.norm(d, axis=1), 1e-12)
    return offsets


@dataclass(frozen=True)
class Judged:
    """A plan's passage of one vessel, as a rule judges it: the dense samples ``t`` and
    ``xy`` ((N, 2)), which of them come ``before`` the closest approach, the side the vessel
    was ``passed`` on, the vessel and own ship's nominal ``route``."""

    t: Array
    xy: Array
    before: NDArray[np.bool_]
    passed: str
    vessel: TrafficVessel
    route: Array


@dataclass(frozen=True)
class Rule:
    """One COLREGs rule as data: the encounter it is for, its wording in reports, whether
    own ship must keep out of the way (then Rule 8 asks that its action be readily apparent),
    the water it keeps own ship out of while planning (``zone``: the zones of one encounter),
    how a plan breaks it (``broken``: a sentence, or None when kept) and its rows in the NLP
    (``sides``: the half-planes of :mod:`asvtraj.traffic.sides` that hold the side the
    front-end kept). The records are :data:`asvtraj.traffic.rulebook.RULES`."""

    kind: EncounterKind
    title: str
    own_ship_acts: bool
    zone: Callable[[Rule, Encounter, TrafficVessel, ShipDomain, Array, float],
                   tuple[Zone, ...]] | None = None
    broken: Callable[[Judged], str | None] | None = None
    sides: Callable[[Zone, Array, Array, float], list[RuleRow]] | None = None


@dataclass(frozen=True)
class Rulebook(Mapping[EncounterKind, Rule]):
    """The rules kept, one record per encounter, read as a mapping from the encounter to its
    rule (immutable, and it crosses to worker processes)."""

    rules: tuple[Rule, ...]

    def __getitem__(self, kind: EncounterKind) -> Rule:
        for rule in self.rules:
            if rule.kind == kind:
                return rule
        raise KeyError(kind)

    def __iter__(self) -> Iterator[EncounterKind]:
        return iter(rule.kind for rule in self.rules)

    def __len__(self) -> int:
        return len(self.rules)

    def with_rule(self, rule: Rule) -> Rulebook:
        """This rulebook with ``rule`` in place of the one for its encounter (or added)."""
        return Rulebook(tuple(r for r in self.rules if r.kind != rule.kind) + (rule,))


@dataclass(frozen=True)
class Zone:
    """Water own ship's centre keeps out of, for one vessel's rule (see the module
    docstring). ``box`` is (ahead_min, ahead_max, port_min, port_max) in the vessel's frame
    (head-on, give-way), or None for a rule that holds ``route`` (own ship's nominal route,
    the stand-on rule) until ``until`` s."""

    name: str
    rule: Rule
    vessel: TrafficVessel
    box: tuple[float, float, float, float] | None = None
    route: Array | None = None
    until: float = math.inf
    domain: ShipDomain | None = None  # the vessel's, which sized the zone

    @property
    def kind(self) -> EncounterKind:
        return self.rule.kind

    def inside(self, points: ArrayLike, t: ArrayLike, local: Array | None = None
               ) -> NDArray[np.bool_]:
        """(N,) whether own ship's centre at ``points`` ((N, 2)) at times ``t`` breaks it;
        ``local``: the points in the vessel's frame, where the caller has them already."""
        t = np.asarray(t, dtype=float).reshape(-1)
        if self.box is None:
            assert self.route is not None  # a zone without a box is held against the route
            return (signed_offsets(points, self.route) > PORT_TOLERANCE) & (t <= self.until)
        if local is None:
            local = in_vessel_frame(points, t, self.vessel)
        a0, a1, p0, p1 = self.box
        return (local[:, 0] >= a0) & (local[:, 0] <= a1) & (local[:, 1] >= p0) & \
            (local[:, 1] <= p1)

    def describe(self) -> str:
        return f"{self.rule.title} for {self.name}"


def zones(rule: Rule, encounter: Encounter, vessel: TrafficVessel, domain: ShipDomain,
          route: Array, until: float) -> tuple[Zone, ...]:
    """The water one encounter's ``rule`` keeps own ship out of, sized by the vessel's
    ``domain`` (none for a rule that only asks for the domain: overtaking, overtaken,
    none)."""
    if rule.zone is None:
        return ()
    return rule.zone(rule, encounter, vessel, domain, route, until)


PAST_HORIZON_S = 600.0  # s after the closest approach within which a crossing vessel is sought


def time_past(vessel: TrafficVessel, route: Array, clear: float, after: float) -> float:
    """When a vessel crossing from port is past own ship's nominal ``route``: its centre more
    than ``clear`` to starboard of the route (it has crossed, stern and a safety distance
    included); ``after`` + :data:`PAST_HORIZON_S` if it never is. Until then a turn to port
    would be for that vessel (Rule 17(c))."""
    t = np.arange(0.0, after + PAST_HORIZON_S, 0.5)
    gone = np.nonzero(signed_offsets(positions(vessel, t), route) < -clear)[0]
    return float(t[gone[0]]) if gone.size else after + PAST_HORIZON_S


@dataclass(frozen=True)
class Verdict:
    """How a plan met one vessel, by the rules of its encounter."""

    passed: str  # port | starboard: the side of own ship the vessel was on at the closest approach
    compliant: bool
    broken: str | None  # which rule, and how
    course_change_deg: float  # the most own ship's course differed from its nominal route's
    speed_change: float  # the average speed to the CPA as a share of cruise, less one (< 0 slower)
    action_lead_s: float | None  # how long before the closest approach the action began
    apparent: bool  # Rule 8: the action is readily apparent (course or speed, see above)
    # the deepest slowing before the closest approach: the least speed over ground as a share
    # of the fastest made before it, once under way (to half or less is readily apparent)
    slowest_share: float = 1.0

    def as_dict(self) -> dict[str, object]:
        return {"passed": self.passed, "compliant": self.compliant, "broken": self.broken,
                "course_change_deg": self.course_change_deg, "speed_change": self.speed_change,
                "slowest_speed_share": self.slowest_share,
                "action_lead_s": self.action_lead_s, "apparent": self.apparent}


def judge(rule: Rule, vessel: TrafficVessel, t: Array, states: Array, cpa_time: float,
          route: Array, cruise: float) -> Verdict:
    """The verdict on a plan sampled at times ``t`` with ``states`` ((N, >= 6): x, y, psi,
    u, v, ...) against ``vessel`` by its encounter's ``rule``, closest at ``cpa_time``;
    ``route`` is own ship's nominal route (what it would have sailed) and ``cruise`` its
    cruise speed."""
    xy, psi = states[:, :2], states[:, 2]
    k = int(np.argmin(np.abs(t - cpa_time)))
    gap = positions(vessel, t[k:k + 1])[0] - xy[k]  # the vessel, seen from own ship
    lateral = -math.sin(psi[k]) * gap[0] + math.cos(psi[k]) * gap[1]  # > 0: to port
    passed = "port" if lateral >= 0.0 else "starboard"
    # The course and speed own ship sailed against its nominal route's, before the CPA.
    before = t <= cpa_time
    course = _route_courses(xy[before], route)
    change = np.degrees(np.abs(wrap_angle(psi[before] - course))) if before.any() else \
        np.zeros(1)
    turn = float(change.max())
    # Speed: how far own ship got by the CPA against how far it would have at cruise (the
    # average speed over ground from the start, so that starting from rest is no slowing).
    sailed = float(np.hypot(*np.diff(xy[before], axis=0).T).sum()) if before.sum() > 1 else 0.0
    slow = sailed / (cruise * (cpa_time - t[0])) - 1.0 if cruise > 0 and cpa_time > t[0] \
        else 0.0
    slowest = _slowest_share(t[before], xy[before], cruise)
    acting = np.nonzero(change > 5.0)[0]
    lead = float(cpa_time - t[before][acting[0]]) if acting.size else None
    if slowest <= APPARENT_SPEED:  # a slowing: it began where the speed fell under cruise
        under = _under_way_slowing(t[before], xy[before], cruise)
        if under is not None and (lead is None or cpa_time - under > lead):
            lead = float(cpa_time - under)
    apparent = turn >= APPARENT_COURSE_DEG or slow <= -APPARENT_SPEED or \
        slowest <= APPARENT_SPEED
    broken = None if rule.broken is None else \
        rule.broken(Judged(t, xy, before, passed, vessel, route))
    return Verdict(passed, broken is None, broken, turn, slow, lead, apparent, slowest)


UNDER_WAY = 0.3  # of the cruise speed: once own ship has made this, a slowing counts


def _speeds(t: Array, xy: Array) -> tuple[Array, Array]:
    """The speed over ground (m/s) between consecutive samples and when each interval ends
    (a repeated sample, a junction knot that two segments share, is skipped)."""
    dt = np.diff(t)
    keep = dt > 1e-9
    return np.hypot(*np.diff(xy, axis=0)[keep].T) / dt[keep], t[1:][keep]


def _slowest_share(t: Array, xy: Array, cruise: float) -> float:
    """The deepest slowing: the least speed over ground as a share of the fastest made
    before it, once own ship is under way (past :data:`UNDER_WAY` of ``cruise``); 1 when it
    never slows."""
    if len(t) < 2 or cruise <= 0.0:
        return 1.0
    v, _ = _speeds(t, xy)
    fastest = np.maximum.accumulate(v) if v.size else v
    going = fastest >= UNDER_WAY * cruise
    return float((v[going] / fastest[going]).min()) if going.any() else 1.0


def _under_way_slowing(t: Array, xy: Array, cruise: float) -> float | None:
    """When (s) own ship, once under way, first fell below :data:`APPARENT_SPEED`'s
    complement of the fastest it had made (its slowing began)."""
    if len(t) < 2:
        return None
    v, ends = _speeds(t, xy)
    fastest = np.maximum.accumulate(v) if v.size else v
    slowing = (fastest >= UNDER_WAY * cruise) & (v < (1.0 - 0.5 * APPARENT_SPEED) * fastest)
    hit = np.nonzero(slowing)[0]
    return float(ends[hit[0]]) if hit.size else None


def _route_courses(points: Array, route: Array) -> Array:
    """The course (rad) of the leg of ``route`` nearest each of ``points``."""
    _, _, d, _ = nearest_leg(points, route)
    return np.arctan2(d[:, 1], d[:, 0])


def turned_to_port(points: Array, route: Array) -> bool:
    """Whether any of ``points`` lies more than :data:`PORT_TOLERANCE` to port of ``route``."""
    return bool(points.size) and bool((signed_offsets(points, route) > PORT_TOLERANCE).any())


def crossed_ahead(xy: Array, t: Array, vessel: TrafficVessel) -> bool:
    """Whether own ship crossed the vessel's track ahead of it: its lateral coordinate in the
    vessel's frame changes sign while it is forward of the vessel's midships (crossing
    between midships and the bow is crossing its bow too, and closer)."""
    local = in_vessel_frame(xy, t, vessel)
    side = np.sign(local[:, 1])
    flips = np.nonzero(side[1:] * side[:-1] < 0.0)[0]
    return bool(np.any(local[flips, 0] > 0.0))

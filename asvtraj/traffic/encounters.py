"""Which encounter each vessel is, by the COLREGs (Rules 13-15, 17), at the departure and from
own ship's view.

Own ship's view at t = 0 is its position and its intended course (the direction of the first
leg of the route it would sail with no traffic, at its cruise speed). For a vessel, with
``bearing`` its relative bearing from own ship (anticlockwise from own course, so positive is
to port) and ``aspect`` own ship's bearing from it, relative to its course:

* ``none``: no risk of collision: the vessel is still, or own ship sailing its nominal route
  would never come within :func:`encounter_range` of it;
* ``overtaking`` (Rule 13): own ship comes up from more than 22.5 deg abaft the vessel's beam
  (|aspect| > 112.5 deg) and closes on it: own ship keeps out of the way, on either side;
* ``overtaken``: the vessel comes up on own ship so (|bearing| > 112.5 deg);
* ``head_on`` (Rule 14): nearly reciprocal courses (within :data:`HEAD_ON_DEG` of opposite)
  with the vessel ahead (|bearing| < :data:`AHEAD_DEG`): both alter to starboard and pass
  port to port;
* ``crossing_give_way`` (Rule 15): the vessel crosses from own ship's starboard side:
  own ship keeps out of its way and does not cross ahead of it;
* ``crossing_stand_on`` (Rule 17): it crosses from port: own ship may act (the vessel is
  planned for on its predicted track, which may never give way) but not by a turn to port.

Sector bounds are NTNU's colav-simulator evaluator's (13 deg head-on, 112.5-247.5 deg stern
sector; its `evaluation` module; Woerner et al. 2018).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from asvtraj.geometry.shapes import wrap_angle
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import STILL_SPEED, positions, velocities

Array = NDArray[np.float64]
HEAD_ON_DEG = 13.0  # courses within this of reciprocal
AHEAD_DEG = 22.5  # and the vessel within this of own ship's bow
STERN_SECTOR_DEG = 112.5  # abaft the beam by more than 22.5 deg


class EncounterKind(StrEnum):
    """The encounters (Rules 13-15, 17), the words ``summary.json`` writes."""

    HEAD_ON = "head_on"
    CROSSING_GIVE_WAY = "crossing_give_way"
    CROSSING_STAND_ON = "crossing_stand_on"
    OVERTAKING = "overtaking"
    OVERTAKEN = "overtaken"
    NONE = "none"


KINDS = tuple(k.value for k in EncounterKind)


@dataclass(frozen=True)
class Encounter:
    """One vessel's encounter with own ship, as classified at t = 0."""

    name: str
    kind: EncounterKind
    bearing_deg: float  # the vessel's relative bearing from own ship, anticlockwise
    aspect_deg: float  # own ship's bearing from the vessel, from its course
    course_difference_deg: float  # its course less own ship's
    cpa_m: float  # the least centre distance if neither altered (own ship on its nominal route)
    tcpa_s: float  # and when
    # Rule 9(b): the fairway in which the vessel is one own ship shall not impede (then
    # ``kind`` is the role own ship plans by, and ``kind_by_rules`` the one of Rules 13-17;
    # asvtraj.traffic.fairways.fairway_role); None: in none.
    fairway: str | None = None
    kind_by_rules: EncounterKind | None = None

    def as_dict(self) -> dict[str, object]:
        return {"encounter": self.kind, "bearing_deg": self.bearing_deg,
                "aspect_deg": self.aspect_deg,
                "course_difference_deg": self.course_difference_deg,
                "nominal_cpa_m": self.cpa_m, "nominal_tcpa_s": self.tcpa_s,
                **({"fairway": self.fairway, "encounter_by_rules_13_17": self.kind_by_rules,
                    "rule_9": f"in fairway {self.fairway!r} and longer than own ship: own "
                    "ship shall not impede it (Rule 9(b)) and keeps out of its way"}
                   if self.fairway is not None else {})}


def encounter_range(safety_distance: float, own_length: float, vessel: TrafficVessel) -> float:
    """The nominal closest approach (m, centre to centre) below which an encounter is a risk
    of collision: three safety distances and both half lengths."""
    return 3.0 * safety_distance + 0.5 * (own_length + vessel.length)


def classify(vessel: TrafficVessel, nominal_t: Array, nominal_xy: Array, course: float,
             safety_distance: float, own_length: float, at: float = 0.0) -> Encounter:
    """The encounter of ``vessel`` with own ship sailing ``nominal_xy`` ((N, 2)) at times
    ``nominal_t`` ((N,): its route with no traffic at its cruise speed), whose course at
    time ``at`` (s from the departure: the plan's start) is ``course`` (rad)."""
    here = nominal_xy[0]
    there = positions(vessel, [at])[0]
    w = velocities(vessel, [at])[0]
    speed = float(np.hypot(*w))
    gap = np.hypot(*(positions(vessel, nominal_t) - nominal_xy).T)
    k = int(np.argmin(gap))
    cpa, tcpa = float(gap[k]), float(nominal_t[k])
    bearing = float(wrap_angle(math.atan2(there[1] - here[1], there[0] - here[0]) - course))
    heading = math.atan2(w[1], w[0]) if speed >= STILL_SPEED else vessel.heading
    aspect = float(wrap_angle(math.atan2(here[1] - there[1], here[0] - there[0]) - heading))
    difference = float(wrap_angle(heading - course))
    deg = math.degrees

    def made(kind: EncounterKind) -> Encounter:
        return Encounter(vessel.name, kind, deg(bearing), deg(aspect), deg(difference), cpa,
                         tcpa)

    if speed < STILL_SPEED or cpa >= encounter_range(safety_distance, own_length, vessel):
        return made(EncounterKind.NONE)
    stern = math.radians(STERN_SECTOR_DEG)
    if abs(aspect) > stern:
        return made(EncounterKind.OVERTAKING)
    if abs(bearing) > stern:
        return made(EncounterKind.OVERTAKEN)
    if abs(abs(difference) - math.pi) <= math.radians(HEAD_ON_DEG) and \
            abs(bearing) <= math.radians(AHEAD_DEG):
        return made(EncounterKind.HEAD_ON)
    return made(EncounterKind.CROSSING_GIVE_WAY if bearing < 0.0
                else EncounterKind.CROSSING_STAND_ON)

"""The COLREGs rules the planner keeps, one record a rule (:class:`asvtraj.traffic.rules.Rule`):
the encounter it is for, its words, whether own ship must act, the water it keeps own ship
out of, how a plan breaks it, and its rows in the NLP. Adding or changing a rule is one
record here (a planner given a rulebook of its own, ``asvtraj.plan(...,
rules=RULES.with_rule(mine))``, uses that instead). The geometry of each zone is in
:mod:`asvtraj.traffic.rules`' module docstring.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import speed
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.encounters import Encounter, EncounterKind
from asvtraj.traffic.rules import (
    BOW_TIME_S,
    FAR,
    Judged,
    Rule,
    Rulebook,
    Zone,
    crossed_ahead,
    time_past,
    turned_to_port,
)
from asvtraj.traffic.sides import clear_of_the_bow, not_to_port, port_side

Array = NDArray[np.float64]


def head_on_zone(rule: Rule, encounter: Encounter, vessel: TrafficVessel, domain: ShipDomain,
                 route: Array, until: float) -> tuple[Zone, ...]:
    """The vessel's starboard side, from its domain abaft its stern to its domain ahead of
    its bow, out to any distance."""
    half_l = 0.5 * vessel.length
    return (Zone(vessel.name, rule, vessel,
                 (-half_l - domain.astern, half_l + domain.ahead, -FAR, 0.0), domain=domain),)


def bow_zone(rule: Rule, encounter: Encounter, vessel: TrafficVessel, domain: ShipDomain,
             route: Array, until: float) -> tuple[Zone, ...]:
    """The water ahead of the vessel's bow, its way until the closest approach and
    BOW_TIME_S beyond (or three times its domain ahead), as wide as its beam and its domain
    either side."""
    half_l, half_w = 0.5 * vessel.length, 0.5 * vessel.width
    bow = max(3.0 * domain.ahead, (max(encounter.tcpa_s, 0.0) + BOW_TIME_S) * speed(vessel))
    return (Zone(vessel.name, rule, vessel,
                 (half_l, half_l + bow, -half_w - domain.starboard, half_w + domain.port),
                 domain=domain),)


def port_of_route_zone(rule: Rule, encounter: Encounter, vessel: TrafficVessel,
                       domain: ShipDomain, route: Array, until: float) -> tuple[Zone, ...]:
    """More than PORT_TOLERANCE to port of own ship's nominal route, until the vessel is
    past it (its stern and its domain astern beyond the route)."""
    r = np.asarray(route, float)
    return (Zone(vessel.name, rule, vessel, None, r,
                 max(until, time_past(vessel, r, 0.5 * vessel.length + domain.astern, until)),
                 domain=domain),)


def _head_on_broken(p: Judged) -> str | None:
    if p.passed == "starboard":
        return "Rule 14: passed starboard to starboard"
    if turned_to_port(p.xy[p.before], p.route):
        return "Rule 14: altered to port"
    return None


def _give_way_broken(p: Judged) -> str | None:
    if crossed_ahead(p.xy, p.t, p.vessel):
        return "Rule 15: crossed ahead of the vessel it gives way to"
    return None


def _stand_on_broken(p: Judged) -> str | None:
    if turned_to_port(p.xy[p.before], p.route):
        return "Rule 17(c): turned to port for a vessel on its port side"
    return None


RULES = Rulebook((
    Rule(EncounterKind.HEAD_ON, "Rule 14 (pass port to port)", True, head_on_zone,
         _head_on_broken, port_side),
    Rule(EncounterKind.CROSSING_GIVE_WAY, "Rule 15 (do not cross ahead)", True, bow_zone,
         _give_way_broken, clear_of_the_bow),
    Rule(EncounterKind.CROSSING_STAND_ON, "Rule 17(c) (no turn to port)", False,
         port_of_route_zone, _stand_on_broken, not_to_port),
    Rule(EncounterKind.OVERTAKING, "Rule 13 (keep out of the way)", True),
    Rule(EncounterKind.OVERTAKEN, "Rule 17 (stand on)", False),
    Rule(EncounterKind.NONE, "no risk of collision", False),
))

"""The independent check of a plan among other vessels, and its records for ``summary.json``.

Nothing here trusts the NLP's discs: the dense trajectory (``per_interval`` samples an
interval) is measured hull to hull against each vessel's predicted footprint at the same
instant, exactly (:func:`asvtraj.traffic.clearance.hull_to_hull`), and own hull must keep
out of the vessel's domain (:func:`asvtraj.traffic.clearance.hull_to_domain`; a round
domain: the least distance must be the safety distance), less :data:`CLEARANCE_TOL`. Each
vessel's encounter (classified by the front-end at t = 0) is then judged by its rule on the
same samples (:func:`asvtraj.traffic.rules.judge`): the side it was passed on, whether own
ship crossed ahead of a vessel it gives way to or turned to port for one on its port side,
and the course and speed change it caused (Rule 8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.trajectory import Trajectory
from asvtraj.scenario.grounding import summary_fields
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import sampled_track
from asvtraj.scenario.vessel import Vessel
from asvtraj.traffic.actions import PlannedAction, SailedAction, sailed_action
from asvtraj.traffic.clearance import hull_to_domain, hull_to_hull
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.encounters import Encounter
from asvtraj.traffic.rulebook import RULES
from asvtraj.traffic.rules import Rule, Rulebook, Verdict, judge

Array = NDArray[np.float64]
CLEARANCE_TOL = 1e-3  # m: the dense check's allowance on the safety distance


@dataclass(frozen=True)
class VesselPassage:
    """How the plan met one vessel."""

    vessel: TrafficVessel
    encounter: Encounter
    rule: Rule  # the encounter's rule, as the plan kept it
    clearance: float  # m, the least hull-to-hull distance
    clearance_time: float  # s, when
    verdict: Verdict
    domain: ShipDomain  # what own hull keeps out of around the vessel
    domain_clearance: float  # m, the least own hull kept outside it (< 0: inside)
    action: SailedAction | None = None  # own ship's, where it keeps out of the way (Rule 8)

    @property
    def safety_distance(self) -> float:
        """The least hull-to-hull distance the domain keeps (m)."""
        return self.domain.least

    def as_dict(self, t_end: float) -> dict[str, object]:
        """The vessel's record in ``summary.json`` (docs/formats.md)."""
        return {**vessel_record(self.vessel, t_end, self.encounter.kind, self.domain),
                "clearance": self.clearance, "clearance_time": self.clearance_time,
                "domain_clearance": self.domain_clearance,
                "passed": self.verdict.passed, "rules": self.verdict.as_dict(),
                "action": None if self.action is None else self.action.as_dict(),
                **self.encounter.as_dict()}


def vessel_record(vessel: TrafficVessel, t_end: float, encounter: str | None = None,
                  domain: ShipDomain | None = None) -> dict[str, object]:
    """A vessel's record in ``summary.json`` before a plan measured it (no plan, or none
    yet): its size, its predicted track over [0, ``t_end``], its encounter and its domain
    (the safety distance kept from it: the least of its domain's four), the plan's fields
    None."""
    return {"name": vessel.name, "length": vessel.length, "width": vessel.width,
            "track": sampled_track(vessel, t_end).tolist(), "clearance": None,
            "clearance_time": None, "encounter": encounter, "passed": None,
            "safety_distance": None if domain is None else domain.least,
            "domain": None if domain is None else domain.as_dict(),
            "source": vessel.source, **summary_fields(vessel, t_end)}


@dataclass(frozen=True)
class TrafficCheck:
    """The plan against every vessel: ``passed`` when each keeps the safety distance."""

    passages: tuple[VesselPassage, ...]
    safety_distance: float  # the least kept from any vessel
    problems: tuple[str, ...]

    @property
    def passed(self) -> bool:
        return not self.problems

    @property
    def min_clearance(self) -> float | None:
        return min((p.clearance for p in self.passages), default=None)

    @property
    def not_apparent(self) -> tuple[VesselPassage, ...]:
        """The vessels own ship had to keep out of the way of (head-on, giving way,
        overtaking) for which its action was not readily apparent (Rule 8(b): a course
        change under 30 deg and no slowing to half speed): reported, not a rule broken, as
        the plan keeps the distance and the side; a watch-keeper on the other vessel may not
        see it coming."""
        return tuple(p for p in self.passages if p.action is not None
                     and not p.action.apparent)

    @property
    def broken(self) -> tuple[str, ...]:
        """The rules the plan broke, one line a vessel."""
        return tuple(f"{p.vessel.name}: {p.verdict.broken}" for p in self.passages
                     if p.verdict.broken)


def check_traffic(trajectory: Trajectory, own: Vessel, vessels: tuple[TrafficVessel, ...],
                  encounters: tuple[Encounter, ...], domains: tuple[ShipDomain, ...],
                  nominal_route: Array, cruise: float, per_interval: int = 10,
                  rules: Rulebook = RULES, planned: tuple[PlannedAction, ...] = (),
                  no_action: tuple[tuple[str, str | None], ...] = (),
                  judged_from: float = -np.inf) -> TrafficCheck:
    """Measure and judge ``trajectory`` against ``vessels`` (see the module docstring) by
    the COLREGs of ``rules``, each vessel's ``domains`` kept; ``nominal_route`` is the route
    own ship would have sailed with no traffic, at ``cruise``; ``planned`` the front-end's
    apparent alterations and ``no_action`` why a vessel had none (for its action's record);
    the domains are judged from ``judged_from`` s on (a re-plan may start nearer a vessel, as
    observed, than its domain: its first seconds may close the gap, not widen it)."""
    t, x, _, _ = trajectory.dense(per_interval)
    passages, problems = [], []
    for v, e, dom in zip(vessels, encounters, domains, strict=True):
        d = hull_to_hull(x[:, :3], t, own.length, own.width, v)
        k = int(np.argmin(d))
        inside = hull_to_domain(x[:, :3], t, own.length, own.width, v, dom)
        inside = np.where(t >= judged_from, inside, np.inf)
        j = int(np.argmin(inside))
        rule = rules[e.kind]
        verdict = judge(rule, v, t, x, float(t[k]), nominal_route, cruise)
        action = None if not rule.own_ship_acts else sailed_action(
            v, dom, own.length, t, x[:, :2], float(t[k]), verdict,
            any(a.vessel == v.name for a in planned), dict(no_action).get(v.name))
        passages.append(VesselPassage(v, e, rule, float(d[k]), float(t[k]), verdict, dom,
                                      float(inside[j]), action))
        judged = np.isfinite(judged_from)
        if dom.model == "round" and not judged and d[k] < dom.least - CLEARANCE_TOL:
            what = "meets" if d[k] < 0.0 else f"comes within {d[k]:.2f} m of"
            problems.append(f"the hull {what} {v.name} at t = {t[k]:.1f} s (safety distance "
                            f"{dom.least:.2f} m)")
        elif (dom.model != "round" or judged) and inside[j] < -CLEARANCE_TOL:
            what = "meets" if d[j] < 0.0 else f"comes {-inside[j]:.2f} m inside the domain of"
            problems.append(f"the hull {what} {v.name} at t = {t[j]:.1f} s (its domain keeps "
                            f"{_domain_words(dom)})")
    least = min((dom.least for dom in domains), default=0.0)
    return TrafficCheck(tuple(passages), least, tuple(problems))


def _domain_words(domain: ShipDomain) -> str:
    return (f"{domain.ahead:.1f} m ahead, {domain.astern:.1f} m astern, "
            f"{domain.starboard:.1f} m to starboard, {domain.port:.1f} m to port")


def summary_records(check: TrafficCheck, t_end: float) -> dict[str, object]:
    """``min_traffic_clearance``, ``traffic`` and ``colregs`` for ``summary.json``."""
    low = check.min_clearance
    return {"min_traffic_clearance": None if low is None or not math.isfinite(low) else low,
            "traffic": [p.as_dict(t_end) for p in check.passages],
            "colregs_broken": list(check.broken)}

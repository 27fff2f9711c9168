"""The independent check of a plan among other vessels, and its records for ``summary.json``.

Nothing here trusts the NLP's discs: the dense trajectory (``per_interval`` samples an
interval) is measured hull to hull against each vessel's predicted footprint at the same
instant, exactly (:func:`asvtraj.traffic.clearance.hull_to_hull`), and the least distance
must be the safety distance (less :data:`CLEARANCE_TOL`). Each vessel's encounter (classified
by the front-end at t = 0) is then judged by its rule on the same samples
(:func:`asvtraj.traffic.rules.judge`): the side it was passed on, whether own ship crossed
ahead of a vessel it gives way to or turned to port for one on its port side, and the
course and speed change it caused (Rule 8).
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
from asvtraj.traffic.clearance import hull_to_hull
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

    def as_dict(self, t_end: float) -> dict[str, object]:
        """The vessel's record in ``summary.json`` (docs/formats.md)."""
        return {**vessel_record(self.vessel, t_end, self.encounter.kind),
                "clearance": self.clearance, "clearance_time": self.clearance_time,
                "passed": self.verdict.passed, "rules": self.verdict.as_dict(),
                **self.encounter.as_dict()}


def vessel_record(vessel: TrafficVessel, t_end: float,
                  encounter: str | None = None) -> dict[str, object]:
    """A vessel's record in ``summary.json`` before a plan measured it (no plan, or none
    yet): its size, its predicted track over [0, ``t_end``] and its encounter, the plan's
    fields None."""
    return {"name": vessel.name, "length": vessel.length, "width": vessel.width,
            "track": sampled_track(vessel, t_end).tolist(), "clearance": None,
            "clearance_time": None, "encounter": encounter, "passed": None,
            "source": vessel.source, **summary_fields(vessel, t_end)}


@dataclass(frozen=True)
class TrafficCheck:
    """The plan against every vessel: ``passed`` when each keeps the safety distance."""

    passages: tuple[VesselPassage, ...]
    safety_distance: float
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
        return tuple(p for p in self.passages if p.rule.own_ship_acts
                     and not p.verdict.apparent)

    @property
    def broken(self) -> tuple[str, ...]:
        """The rules the plan broke, one line a vessel."""
        return tuple(f"{p.vessel.name}: {p.verdict.broken}" for p in self.passages
                     if p.verdict.broken)


def check_traffic(trajectory: Trajectory, own: Vessel, vessels: tuple[TrafficVessel, ...],
                  encounters: tuple[Encounter, ...], safety_distance: float,
                  nominal_route: Array, cruise: float, per_interval: int = 10,
                  rules: Rulebook = RULES) -> TrafficCheck:
    """Measure and judge ``trajectory`` against ``vessels`` (see the module docstring) by
    the COLREGs of ``rules``; ``nominal_route`` is the route own ship would have sailed with
    no traffic, at ``cruise``."""
    t, x, _, _ = trajectory.dense(per_interval)
    passages, problems = [], []
    for v, e in zip(vessels, encounters, strict=True):
        d = hull_to_hull(x[:, :3], t, own.length, own.width, v)
        k = int(np.argmin(d))
        rule = rules[e.kind]
        verdict = judge(rule, v, t, x, float(t[k]), nominal_route, cruise)
        passages.append(VesselPassage(v, e, rule, float(d[k]), float(t[k]), verdict))
        if d[k] < safety_distance - CLEARANCE_TOL:
            what = "meets" if d[k] < 0.0 else f"comes within {d[k]:.2f} m of"
            problems.append(f"the hull {what} {v.name} at t = {t[k]:.1f} s (safety distance "
                            f"{safety_distance:.2f} m)")
    return TrafficCheck(tuple(passages), safety_distance, tuple(problems))


def summary_records(check: TrafficCheck, t_end: float) -> dict[str, object]:
    """``min_traffic_clearance``, ``traffic`` and ``colregs`` for ``summary.json``."""
    low = check.min_clearance
    return {"min_traffic_clearance": None if low is None or not math.isfinite(low) else low,
            "traffic": [p.as_dict(t_end) for p in check.passages],
            "colregs_broken": list(check.broken)}

"""The plan in each narrow channel or fairway (COLREGs Rule 9), measured on the dense
trajectory, independently of the rows the NLP held.

For each fairway: whether own ship ran along it, crossed it, both or neither; the time its
centre was inside, and of the time along it the share on the starboard side of the
centreline for its course (the cross-section's middle, :mod:`asvtraj.traffic.fairways`),
the least distance into the starboard half, and how long the starboard half was narrower
than the hull's beam (where nothing is held); each crossing's angle to the axis, from the
course made good between entering and leaving; time sailed against a one-way fairway; and
the larger vessels in it own ship kept out of the way of (Rule 9(b)), with the rule's
verdict on each. The words of the verdict say all of it in a line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.trajectory import Trajectory
from asvtraj.check.traffic import TrafficCheck
from asvtraj.scenario.records import Fairway
from asvtraj.traffic.fairways import SQUARE_DEG, FairwayFrame, RouteNote, half_beam_room

Array = NDArray[np.float64]
STARBOARD_TOL = 1e-3  # m: a centre this near the centreline counts as on the starboard side


@dataclass(frozen=True)
class FairwayPassage:
    """How the plan used one fairway."""

    fairway: Fairway
    relation: str  # along | crossing | along and crossing | inside | not entered
    inside_s: float
    along_s: float
    starboard_share: float | None  # of the time along it, on the starboard side
    least_starboard_m: float | None  # the least distance into the starboard half, along it
    narrow_s: float  # s along it where the starboard half is narrower than the beam
    crossings: tuple[tuple[float, float, float], ...]  # (t in, t out, angle deg)
    against_s: float  # s along a one-way fairway against its direction
    vessels: tuple[tuple[str, str | None], ...]  # (larger vessel in it, the rule broken)
    route: RouteNote | None = None

    @property
    def least_crossing_deg(self) -> float | None:
        return min((a for _, _, a in self.crossings), default=None)

    @property
    def verdict(self) -> str:
        """The plan in this fairway, in words."""
        words = []
        if self.relation == "not entered":
            words.append("not entered")
        if self.along_s > 0.0 and self.starboard_share is not None:
            words.append(f"along it for {self.along_s:.0f} s, {self.starboard_share:.0%} of "
                         "the time on the starboard side of the centreline (Rule 9(a))")
        if self.narrow_s > 0.0:
            words.append(f"for {self.narrow_s:.0f} s the starboard half is narrower than the "
                         "hull's beam: not held there")
        for _, _, angle in self.crossings:
            words.append(f"crossed at {angle:.0f} deg to its axis" + (
                " (at right angles)" if angle >= SQUARE_DEG else
                " (not at right angles, Rule 9(d): the water did not allow a squarer one)"))
        if self.against_s > 0.0:
            words.append(f"{self.against_s:.0f} s against its one-way direction")
        for name, broken in self.vessels:
            words.append(f"kept out of the way of {name}, larger and in it (Rule 9(b))"
                         if broken is None else f"impeded {name} (Rule 9(b)): {broken}")
        if self.route is not None:
            words += list(self.route.notes)
        return "; ".join(words)

    def as_dict(self) -> dict[str, object]:
        """Its record in ``summary.json`` (``colregs.fairways``, docs/formats.md)."""
        return {"name": self.fairway.name, "relation": self.relation,
                "inside_s": self.inside_s, "along_s": self.along_s,
                "starboard_share": self.starboard_share,
                "least_starboard_offset_m": self.least_starboard_m,
                "narrow_s": self.narrow_s,
                "crossings": [{"t_in": a, "t_out": b, "angle_deg": g}
                              for a, b, g in self.crossings],
                "least_crossing_angle_deg": self.least_crossing_deg,
                "against_one_way_s": self.against_s,
                "larger_vessels": [{"name": n, "not_impeded": b is None, "broken": b}
                                   for n, b in self.vessels],
                "verdict": self.verdict,
                "frontend": None if self.route is None else self.route.as_dict(),
                **self.fairway.as_dict()}


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """The (first, last) indices of each run of True in ``mask``."""
    out, start = [], None
    for k, flag in enumerate(mask):
        if flag and start is None:
            start = k
        if (not flag or k == len(mask) - 1) and start is not None:
            out.append((start, k if flag else k - 1))
            start = None
    return out


def check_fairways(trajectory: Trajectory, fairways: Sequence[Fairway], beam: float,
                   traffic: TrafficCheck | None = None,
                   notes: Sequence[RouteNote] = (), per_interval: int = 10
                   ) -> tuple[FairwayPassage, ...]:
    """Measure ``trajectory`` in each of ``fairways`` (see the module docstring), with the
    hull's ``beam``, the traffic check's verdicts on the larger vessels in them and the
    front-end's ``notes``."""
    t, x, _, _ = trajectory.dense(per_interval)
    xy, psi = x[:, :2], x[:, 2]
    dt = np.diff(t, append=t[-1])  # each sample stands for the time to the next
    by_name = {n.fairway: n for n in notes}
    out = []
    for fairway in fairways:
        frame = FairwayFrame.of(fairway)
        inside = frame.inside(xy)
        along = inside & frame.along(psi)
        offset, half = frame.starboard_offsets(xy, psi)
        room = along & np.asarray(half_beam_room(np.nan_to_num(half), beam))
        narrow_s = float(dt[along & ~room].sum())
        along_s = float(dt[along].sum())
        on_starboard = along & (np.nan_to_num(offset, nan=-np.inf) >= -STARBOARD_TOL)
        share = float(dt[on_starboard].sum()) / along_s if along_s > 0.0 else None
        least = float(np.nanmin(offset[along])) if along.any() else None
        crossings = []
        for i, j in _runs(inside & ~along):
            if i == 0 or j == len(t) - 1:
                continue  # started or ended in it: not a crossing
            a, b = i - 1, j + 1  # just outside, either end
            if inside[a] or inside[b]:
                continue  # turned onto or off the fairway's axis inside it: not across
            crossings.append((float(t[i]), float(t[j]),
                              frame.crossing_angle(xy[a], xy[b])))
        against = along & (frame.sense(psi) < 0.0) if fairway.one_way else \
            np.zeros(len(t), dtype=bool)
        relation = ("along and crossing" if along_s > 0.0 and crossings else
                    "along" if along_s > 0.0 else "crossing" if crossings else
                    "inside" if inside.any() else "not entered")
        vessels = tuple((p.vessel.name, p.verdict.broken) for p in
                        (traffic.passages if traffic is not None else ())
                        if p.encounter.fairway == fairway.name)
        out.append(FairwayPassage(fairway, relation, float(dt[inside].sum()), along_s, share,
                                  least, narrow_s, tuple(crossings),
                                  float(dt[against].sum()), vessels,
                                  by_name.get(fairway.name)))
    return tuple(out)


def fairway_line(passages: Sequence[FairwayPassage]) -> str | None:
    """One console line on the fairways (None: the scenario has none)."""
    if not passages:
        return None
    return "fairways: " + " | ".join(f"{p.fairway.name}: {p.verdict}" for p in passages)


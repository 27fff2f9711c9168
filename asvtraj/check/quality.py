"""Whether a plan is one a boat should sail: how much it turns against its route, how slow it
gets underway, whether it backs up, how often a thruster reverses (``summary.json``'s
``quality``; the robustness tests hold random maps to these).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from asvtraj.backend.trajectory import Trajectory
from asvtraj.geometry.shapes import wrap_angle
from asvtraj.scenario.vessel import Vessel

SPEED_SAMPLES_S = 0.05  # s between the time-uniform samples of the quality figures
ASTERN_SPEED = 0.01  # m/s: sailing astern faster than this is a reversal
THRUST_DEADBAND = 0.05  # of the thrust range: a thruster reverses when it crosses this band
ARRIVAL_HULLS = 2.0  # the final approach: the last this many hull lengths of the path
SPEED_STEP = 0.03  # m/s: a rise of the speed by this much on the way in is a step


@dataclass(frozen=True)
class Quality:
    """Whether a plan is one a boat should sail (issue-level figures, in summary.json):
    how much it turns against its route, how slow it gets underway, whether it backs up, how
    often a thruster reverses."""

    turning_deg: float  # integral of |r| dt
    route_turning_deg: float  # the route's own: start heading, its legs, goal heading
    median_speed: float  # m/s, speed through the water, over time
    least_speed_underway: float  # m/s, between first reaching the median and last leaving it
    # spells sailing astern over ground (u + the current along the heading < -ASTERN_SPEED)
    # outside astern berth legs: holding station in a current is not sailing astern
    reversals: int
    thrust_reversals: int  # times a thruster swung across the dead band, both thrusters
    # The final approach (the last ARRIVAL_HULLS hull lengths of the path), which a boat
    # coming alongside sails straight and slowing down:
    arrival_turn_deg: float = 0.0  # integral of |r| dt in it
    arrival_heading_spread_deg: float = 0.0  # the most the heading strays from the final one
    arrival_thrust_reversals: int = 0
    arrival_speed_steps: int = 0  # times the speed rose again (by SPEED_STEP) on the way in
    # The most of a thruster's forward (or reverse) limit the plan asks for, at any time:
    # 1 - this is what it leaves the tracking controller.
    thrust_share_max: float = 0.0

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def route_turning(route: np.ndarray, start_heading: float, goal_heading: float) -> float:
    """How much (rad) a boat turns that follows ``route`` from ``start_heading`` and ends at
    the nearest equivalent of ``goal_heading``: the sum of the turns between its legs."""
    headings = [start_heading]
    for a, b in zip(route[:-1], route[1:], strict=True):
        if np.linalg.norm(b - a) > 1e-9:
            d = math.atan2(b[1] - a[1], b[0] - a[0])
            headings.append(headings[-1] + float(wrap_angle(d - headings[-1])))
    headings.append(headings[-1] + float(wrap_angle(goal_heading - headings[-1])))
    return float(np.abs(np.diff(headings)).sum())


def quality(trajectory: Trajectory, route: np.ndarray, start_heading: float,
            goal_heading: float, vessel: Vessel, astern_segments: Sequence[int] = (),
            current: tuple[float, float] = (0.0, 0.0)) -> Quality:
    """The :class:`Quality` figures of ``trajectory`` against its ``route`` ((M, 2)), in the
    ``current`` (east, north, m/s) it was planned for: u and v are through the water."""
    t = np.arange(trajectory.t_start, trajectory.t_end, SPEED_SAMPLES_S)
    t = np.append(t, trajectory.t_end)
    x, F, _ = trajectory.sample(t)  # noqa: N806
    turning = float(np.trapezoid(np.abs(x[:, 5]), t))
    speed = np.hypot(x[:, 3], x[:, 4])
    median = float(np.median(speed))
    above = np.nonzero(speed >= median)[0]
    underway = speed[above[0]:above[-1] + 1] if above.size else speed
    ends = np.cumsum([0.0, *trajectory.segment_times]) + trajectory.t_start
    astern = np.zeros(len(t), dtype=bool)
    for s in astern_segments:
        astern |= (t >= ends[s]) & (t <= ends[s + 1])
    ahead = x[:, 3] + current[0] * np.cos(x[:, 2]) + current[1] * np.sin(x[:, 2])
    backing = (ahead < -ASTERN_SPEED) & ~astern
    reversals = int(np.count_nonzero(np.diff(backing.astype(int)) == 1) + backing[0])
    band = THRUST_DEADBAND * (vessel.thrust_max - vessel.thrust_min)
    flips = _thrust_flips(F, band)
    # The final approach: where less than ARRIVAL_HULLS hull lengths of path remain.
    step = np.hypot(*np.diff(x[:, :2], axis=0).T)
    remaining = np.concatenate([np.cumsum(step[::-1])[::-1], [0.0]])
    final = remaining <= ARRIVAL_HULLS * vessel.length
    spread = np.degrees(np.abs(wrap_angle(x[final, 2] - x[-1, 2])))
    return Quality(turning_deg=math.degrees(turning),
                   route_turning_deg=math.degrees(route_turning(route, start_heading,
                                                                goal_heading)),
                   median_speed=median, least_speed_underway=float(underway.min()),
                   reversals=reversals, thrust_reversals=flips,
                   arrival_turn_deg=math.degrees(float(np.trapezoid(np.abs(x[final, 5]),
                                                                    t[final]))),
                   arrival_heading_spread_deg=float(spread.max()),
                   arrival_thrust_reversals=_thrust_flips(F[final], band),
                   arrival_speed_steps=_rises(speed[final], SPEED_STEP),
                   thrust_share_max=thrust_share(F, vessel))


def thrust_share(F: np.ndarray, vessel: Vessel) -> float:  # noqa: N803
    """The most of its forward or reverse limit either thruster reaches in ``F`` ((n, 2))."""
    share = np.where(F >= 0.0, F / vessel.thrust_max, F / vessel.thrust_min)
    return float(share.max()) if share.size else 0.0


def _thrust_flips(F: np.ndarray, band: float) -> int:  # noqa: N803
    """How often either thruster swings from beyond +band to beyond -band or back."""
    flips = 0
    for k in (0, 1):
        side = np.where(F[:, k] > band, 1, np.where(F[:, k] < -band, -1, 0))
        side = side[side != 0]
        flips += int(np.count_nonzero(np.diff(side) != 0))
    return flips


def _rises(speed: np.ndarray, step: float) -> int:
    """How many separate times ``speed`` rises by ``step`` or more on its way down (a
    slow-down in two steps has one): a rise begins ``step`` above the least it fell to, and
    ends when it falls ``step`` below the most it rose to."""
    rises, low, high, rising = 0, math.inf, -math.inf, False
    for v in speed:
        if rising:
            high = max(high, v)
            if v <= high - step:
                rising, low = False, v
        else:
            low = min(low, v)
            if v >= low + step:
                rising, high, rises = True, v, rises + 1
    return rises

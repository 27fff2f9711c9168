"""The mission an autopilot sails: the fewest waypoints whose straight legs keep to the
planned path, each leg with the speed that sails it in the plan's time.

**Terms.** A *waypoint* is a point of the planned centre path the mission keeps; a *leg* is
the straight line between two consecutive ones; the *acceptance radius* r
(:data:`ACCEPTANCE_RADIUS`) is where an autopilot counts a waypoint reached (MAVLink
``NAV_WAYPOINT`` param2, MOOS ``capture_radius``): within it the boat no longer steers for
the waypoint, so the mission cannot hold it to the path there.

**The fit.** The path is sampled at most about :data:`SAMPLE_STEP` apart, knot interval by
knot interval (``h``, the largest step between samples, is measured). Then Douglas-Peucker
on the samples, with two changes: a sample within r of a leg's ends is not judged (and never
becomes a waypoint), so consecutive waypoints are at least r apart; and a leg is split, at
its worst sample, where a sample strays more than ``tolerance - sag`` across the leg, else
(the geometry kept) where sailing the leg at one speed would put the boat more than
``along`` (one hull length by default) ahead of or behind where the plan has it at that time.
``sag`` is the most the path leaves the straight line between two consecutive samples: the
path is a parabola in time within a knot interval (the trapezoid's quadratic states), whose
distance from a chord is largest at the chord's middle time, so ``sag`` is measured exactly
there.

**The bound.** Every point of the path farther than r + h from its leg's ends lies within
``tolerance`` of the leg, and every point of a leg farther than r + h from its ends lies
within ``tolerance`` of the path: the samples around such a point were judged (within
``tolerance - sag`` of the leg, and so is the chord between them, distance to a segment being
convex) and the path keeps within ``sag`` of that chord; the other way, the path's projection
onto the leg runs continuously from one end to the other, so it passes every point p of the
leg, from a path point whose nearest leg point is p. Douglas-Peucker's split points do not
depend on the tolerance, only where it stops does, so on the same samples a tighter
tolerance keeps every waypoint a looser one keeps; a timing split (tried only where the
geometry holds) can change where the splitting goes next, so with timing splits a tighter
tolerance gives at least as many waypoints as a rule rather than a theorem (the tests check
it).

**The default tolerance** (:func:`mission_tolerance`) is half what the plan keeps beyond the
hull: 0.5 x min(the margin, the plan's least hull clearance), the margin being the one the
planner kept (``planner.margin``, else :data:`asvtraj.world.margins.DEFAULT_MARGIN`, 0.3 m);
0.15 m for the Kingfisher in open water. A boat on the legs then keeps at least half that
clearance. It is at least :data:`BEAM_SHARE` of the beam, so a plan that grazes an obstacle
still gets a mission of a sensible size.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.trajectory import Trajectory
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.world.margins import DEFAULT_MARGIN

Array = NDArray[np.float64]
ACCEPTANCE_RADIUS = 0.5  # m, NAV_WAYPOINT param2 and MOOS capture_radius
SAMPLE_STEP = 0.01  # m, about the most the path moves between two samples
MARGIN_SHARE = 0.5  # of what the plan keeps beyond the hull, the most a leg strays
BEAM_SHARE = 0.02  # of the beam, the least default tolerance
ALONG_LENGTHS = 1.0  # hull lengths: the most a leg's one speed puts the boat off the plan


def mission_tolerance(summary: dict[str, Any]) -> float:
    """The default cross-track tolerance (m) of a run's mission, from its ``summary.json``
    (see the module docstring)."""
    margins = (summary.get("frontend") or {}).get("margins") or {}
    margin = margins.get("wanted") or DEFAULT_MARGIN  # none kept (given waypoints): default
    clearance = summary.get("min_hull_clearance")
    clearance = math.inf if clearance is None else max(float(clearance), 0.0)
    return max(MARGIN_SHARE * min(margin, clearance), BEAM_SHARE * summary["vessel"]["width"])


def path_samples(trajectory: Trajectory, step: float = SAMPLE_STEP
                 ) -> tuple[Array, Array, float, float]:
    """Times (N,), positions (N, 2), ``sag`` and ``h`` (m; see the module docstring) of the
    planned path sampled about ``step`` apart, each knot interval evenly in time."""
    times, middles = [], []
    for seg in trajectory.segments:
        t = seg.t
        length = np.hypot(*np.diff(seg.x[:, :2], axis=0).T)
        n = np.maximum(1, np.ceil(length / step)).astype(int)
        first = np.repeat(np.cumsum(n) - n, n)
        k = (np.arange(int(n.sum())) - first) / np.repeat(n, n)  # 0 .. < 1 in each interval
        start, width = np.repeat(t[:-1], n), np.repeat(np.diff(t), n)
        times.append(np.append(start + k * width, t[-1]))
        middles.append(start + (k + 0.5 / np.repeat(n, n)) * width)
    t = np.concatenate(times)
    keep = np.concatenate([[True], np.diff(t) > 1e-12])  # a junction once
    t = t[keep]
    mid = np.concatenate(middles)
    xy = trajectory.sample(t)[0][:, :2]
    xy_mid = trajectory.sample(mid)[0][:, :2]
    # the middle of each sample pair: the pairs are in order, one per middle time
    pairs = np.searchsorted(t, mid)
    chord_mid = 0.5 * (xy[pairs - 1] + xy[pairs])
    sag = float(np.hypot(*(xy_mid - chord_mid).T).max()) if len(mid) else 0.0
    h = float(np.hypot(*np.diff(xy, axis=0).T).max()) if len(t) > 1 else 0.0
    return t, xy, sag, h


def _off_leg(q: Array, a: Array, b: Array) -> Array:
    """(M,) distances of the points ``q`` from the segment a-b."""
    d = b - a
    square = float(d @ d)
    w = np.zeros(len(q)) if square == 0.0 else np.clip((q - a) @ d / square, 0.0, 1.0)
    distance: NDArray[np.float64] = np.hypot(*(q - a - w[:, None] * d).T)
    return distance


def fit_waypoints(t: Array, xy: Array, tolerance: float, along: float,
                  radius: float = ACCEPTANCE_RADIUS) -> list[int]:
    """The indices of the samples kept as waypoints (see the module docstring), the first
    and the last included; ``tolerance`` is the cross-track allowance the samples get."""
    s = arc_lengths(xy)
    keep = {0, len(t) - 1}
    stack = [(0, len(t) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        q = xy[i + 1:j]
        judged = (np.hypot(*(q - xy[i]).T) >= radius) & (np.hypot(*(q - xy[j]).T) >= radius)
        if not judged.any():
            continue
        cross = np.where(judged, _off_leg(q, xy[i], xy[j]), -1.0)
        k = int(np.argmax(cross))
        if cross[k] <= tolerance:
            share = (t[i + 1:j] - t[i]) / (t[j] - t[i])
            late = np.where(judged, np.abs(s[i + 1:j] - s[i] - share * (s[j] - s[i])), -1.0)
            k = int(np.argmax(late))
            if late[k] <= along:
                continue
        k += i + 1
        keep.add(k)
        stack += [(i, k), (k, j)]
    return sorted(keep)


def mission_waypoints(trajectory: Trajectory, tolerance: float, along: float
                      ) -> tuple[Array, Array]:
    """(K, 2) positions and (K,) speeds (m/s) of the mission: each speed is the leg's into
    that waypoint, its length over the plan's time for it (the first is the first leg's).
    ``tolerance`` (m) bounds the legs across the path, ``along`` (m) the timing along it
    (see the module docstring)."""
    step = SAMPLE_STEP
    t, xy, sag, _ = path_samples(trajectory, step)
    while sag > 0.1 * tolerance and step > 1e-4:  # a tight turn: sample it finer
        step /= 4.0
        t, xy, sag, _ = path_samples(trajectory, step)
    kept = fit_waypoints(t, xy, tolerance - sag, along)
    points = xy[kept]
    legs = np.hypot(*np.diff(points, axis=0).T)
    speeds = legs / np.diff(t[kept]) if len(kept) > 1 else np.zeros(0)
    return points, np.concatenate([speeds[:1] if len(speeds) else [0.0], speeds])


def cruise_speed(speeds: Array, points: Array) -> float:
    """The speed most of the mission is sailed at: the median of the legs' speeds weighted
    by their lengths (the one speed MOOS takes, QGroundControl's ``cruiseSpeed``)."""
    if len(speeds) < 2:
        return float(speeds[0]) if len(speeds) else 0.0
    legs = np.hypot(*np.diff(points, axis=0).T)
    order = np.argsort(speeds[1:])
    weight = np.cumsum(legs[order])
    return float(speeds[1:][order][np.searchsorted(weight, 0.5 * weight[-1])])

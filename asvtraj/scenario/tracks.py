"""Other vessels' predicted motion: where each is, which way its hull lies and how fast it
goes, at any time.

Terms (``CONTRACT.md``, round 3): a vessel's *track* is piecewise linear in time through its
knots (t, x, y), t in seconds from the departure, at constant velocity before the first knot
and after the last (that of the nearest leg); its *footprint* is a ``length`` x ``width``
rectangle centred on its position and turned along its velocity, or along its ``heading``
while it is still. The record itself is :class:`asvtraj.scenario.records.TrafficVessel`;
these functions read it, vectorised over times.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.hull import hull_corners
from asvtraj.scenario.records import TrafficVessel

Array = NDArray[np.float64]
STILL_SPEED = 0.05  # m/s: slower than this a vessel is still, its footprint on its heading


def _knots(vessel: TrafficVessel) -> tuple[Array, Array]:
    k = np.asarray(vessel.track, dtype=float).reshape(-1, 3)
    return k[:, 0], k[:, 1:]


def _leg(vessel: TrafficVessel, t: Array) -> NDArray[np.int64]:
    """The leg (0 .. knots - 2) that holds each time: before the first knot the first, after
    the last the last."""
    times, _ = _knots(vessel)
    return np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)


def velocities(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 2) m/s: the vessel's velocity over ground at each of ``t`` ((N,) s)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    times, xy = _knots(vessel)
    k = _leg(vessel, t)
    return (xy[k + 1] - xy[k]) / (times[k + 1] - times[k])[:, None]


def positions(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 2) m: where the vessel's centre is at each of ``t``."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    times, xy = _knots(vessel)
    k = _leg(vessel, t)
    return xy[k] + velocities(vessel, t) * (t - times[k])[:, None]


def headings(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N,) rad: which way the footprint lies, along the velocity (the vessel's ``heading``
    while it is still)."""
    v = velocities(vessel, t)
    moving = np.hypot(v[:, 0], v[:, 1]) >= STILL_SPEED
    return np.where(moving, np.arctan2(v[:, 1], v[:, 0]), vessel.heading)


def poses(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 3): x, y and the footprint's heading at each of ``t``."""
    return np.column_stack([positions(vessel, t), headings(vessel, t)])


def footprints(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 4, 2): the footprint's corners at each of ``t``."""
    return hull_corners(poses(vessel, t), vessel.length, vessel.width)


def sampled_track(vessel: TrafficVessel, t_end: float, step: float = 1.0) -> Array:
    """(M, 3) rows (t, x, y) covering [0, ``t_end``]: the track's own knots inside it, and
    points every ``step`` s (summary.json's predicted track)."""
    times, _ = _knots(vessel)
    grid = np.union1d(np.arange(0.0, t_end, step), times[(times > 0.0) & (times < t_end)])
    grid = np.append(grid, t_end)
    return np.column_stack([grid, positions(vessel, grid)])


def speed(vessel: TrafficVessel, t: float = 0.0) -> float:
    """The vessel's speed over ground (m/s) at ``t``."""
    return float(np.hypot(*velocities(vessel, [t])[0]))

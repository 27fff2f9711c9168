"""Other vessels' predicted motion: where each is, which way its hull lies and how fast it
goes, at any time.

Terms (docs/scenario.md, "Traffic"): a vessel's *track* is piecewise linear in time through its
knots (t, x, y), t in seconds from the departure, at constant velocity before the first knot
and after the last (that of the nearest leg); its *footprint* is a ``length`` x ``width``
rectangle centred on its position and turned along its velocity, or along its ``heading``
while it is still. The record itself is :class:`asvtraj.scenario.records.TrafficVessel`;
these functions read it, vectorised over times.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.hull import hull_corners
from asvtraj.scenario.records import TrafficVessel

Array = NDArray[np.float64]
STILL_SPEED = 0.05  # m/s: slower than this a vessel is still, its footprint on its heading


@lru_cache(maxsize=256)
def _knots(vessel: TrafficVessel) -> tuple[Array, Array]:
    """The track's times and positions as (read-only) arrays, made once per vessel: the
    search asks for positions thousands of times."""
    k = np.asarray(vessel.track, dtype=float).reshape(-1, 3)
    times, xy = k[:, 0].copy(), k[:, 1:].copy()
    times.flags.writeable = xy.flags.writeable = False
    return times, xy


def _leg(vessel: TrafficVessel, t: Array) -> NDArray[np.int64]:
    """The leg (0 .. knots - 2) that holds each time: before the first knot the first, after
    the last the last."""
    times, _ = _knots(vessel)
    return np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)


def _on_legs(vessel: TrafficVessel, t: ArrayLike) -> tuple[Array, Array, Array, Array]:
    """Each time ``t`` as an (N,) array, the start of its leg (t and x, y) and the leg's
    velocity, the last three broadcastable against (N,) and (N, 2): for a constant-velocity
    track, the usual case, one leg serves every time ((1,) and (1, 2), no leg search)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    times, xy = _knots(vessel)
    if len(times) == 2:
        return t, times[:1], xy[:1], (xy[1:] - xy[:1]) / (times[1] - times[0])
    k = _leg(vessel, t)
    return t, times[k], xy[k], (xy[k + 1] - xy[k]) / (times[k + 1] - times[k])[:, None]


def _heading_of(vessel: TrafficVessel, v: Array) -> Array:
    """Which way the footprint lies for velocities ``v`` ((M, 2)): along them, or the
    vessel's ``heading`` slower than :data:`STILL_SPEED`."""
    moving = np.hypot(v[:, 0], v[:, 1]) >= STILL_SPEED
    return np.where(moving, np.arctan2(v[:, 1], v[:, 0]), vessel.heading)


def velocities(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 2) m/s: the vessel's velocity over ground at each of ``t`` ((N,) s)."""
    t, _, _, v = _on_legs(vessel, t)
    return np.repeat(v, len(t), axis=0) if len(v) == 1 else v


def positions(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 2) m: where the vessel's centre is at each of ``t``."""
    t, t0, xy0, v = _on_legs(vessel, t)
    return xy0 + v * (t - t0)[:, None]


def headings(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N,) rad: which way the footprint lies, along the velocity (the vessel's ``heading``
    while it is still)."""
    return poses(vessel, t)[:, 2]


def poses(vessel: TrafficVessel, t: ArrayLike) -> Array:
    """(N, 3): x, y and the footprint's heading at each of ``t``."""
    t, t0, xy0, v = _on_legs(vessel, t)
    psi = _heading_of(vessel, v)
    return np.column_stack([xy0 + v * (t - t0)[:, None],
                            np.repeat(psi, len(t)) if len(psi) == 1 else psi])


def axes(vessel: TrafficVessel, t: ArrayLike) -> tuple[Array, Array, Array]:
    """Where the centre is ((N, 2)) and the cosine and sine of the footprint's heading
    ((N,), or (1,) for a constant-velocity track) at each of ``t``: the vessel's frame, as
    the search asks for it thousands of times."""
    t, t0, xy0, v = _on_legs(vessel, t)
    centre = xy0 + v * (t - t0)[:, None]
    if len(v) == 1:
        c, s = _constant_axes(vessel)
        return centre, c, s
    psi = _heading_of(vessel, v)
    return centre, np.cos(psi), np.sin(psi)


@lru_cache(maxsize=256)
def _constant_axes(vessel: TrafficVessel) -> tuple[Array, Array]:
    """A constant-velocity track's heading as (1,) cosine and sine, made once per vessel."""
    psi = _heading_of(vessel, _on_legs(vessel, 0.0)[3])
    return np.cos(psi), np.sin(psi)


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
    return float(np.hypot(*_on_legs(vessel, t)[3][0]))

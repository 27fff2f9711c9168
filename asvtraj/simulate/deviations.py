"""What the other vessels do that their prediction did not say, for the Monte-Carlo trials:
each vessel's course off by a little, its speed off by a share, now and then a late turn,
and its reported position off by AIS-like noise. A trial's vessels sail these deviated
tracks while own boat tracks the plan made for the predicted ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import positions

Array = NDArray[np.float64]

TRIAL_COURSE_DEG = 3.0  # each vessel's course off by a normal error of this spread
TRIAL_SPEED = 0.10  # its speed scaled by a factor within 1 +- this
TRIAL_TURN_CHANCE = 0.25  # the chance it makes a turn nobody predicted, at a random time,
TRIAL_TURN_DEG = 15.0  # of up to this, either way
TRIAL_AIS_POSITION = 0.5  # m: its position off by a normal error of this spread, per axis
TRACK_STEP_S = 1.0  # s between the knots of a deviated track


@dataclass(frozen=True)
class Deviation:
    """One vessel's deviation in one trial."""

    course: float  # rad, the whole track turned about its start
    speed_factor: float
    turn_at: float | None  # s; None: no late turn
    turn: float  # rad, to port positive
    offset: tuple[float, float]  # m, the position error (east, north)

    def as_dict(self) -> dict[str, float | None]:
        return {"course_deg": math.degrees(self.course), "speed_factor": self.speed_factor,
                "turn_at_s": self.turn_at, "turn_deg": math.degrees(self.turn),
                "offset_east": self.offset[0], "offset_north": self.offset[1]}


def draw_deviation(rng: np.random.Generator, duration: float) -> Deviation:
    """A deviation for a plan of ``duration`` s, from ``rng``."""
    course = math.radians(float(rng.normal(0.0, TRIAL_COURSE_DEG)))
    speed = float(rng.uniform(1.0 - TRIAL_SPEED, 1.0 + TRIAL_SPEED))
    turning = bool(rng.uniform() < TRIAL_TURN_CHANCE)
    at = float(rng.uniform(0.0, duration))
    turn = math.radians(float(rng.uniform(-TRIAL_TURN_DEG, TRIAL_TURN_DEG)))
    east, north = rng.normal(0.0, TRIAL_AIS_POSITION, 2)
    offset = (float(east), float(north))
    return Deviation(course, speed, at if turning else None, turn if turning else 0.0,
                     offset)


def _turned(d: Array, angle: float) -> Array:
    c, s = math.cos(angle), math.sin(angle)
    return np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]])


def deviated(vessel: TrafficVessel, deviation: Deviation, duration: float) -> TrafficVessel:
    """``vessel`` sailing with ``deviation`` over ``duration`` s (and a little beyond): its
    predicted motion from its start at ``speed_factor`` times the pace, turned by ``course``
    about the start, turned again by ``turn`` about where it is at ``turn_at``, all shifted
    by ``offset``; a track of knots every :data:`TRACK_STEP_S`."""
    t = np.arange(0.0, duration + 10.0 * TRACK_STEP_S, TRACK_STEP_S)
    start = positions(vessel, [0.0])[0]
    path = start + _turned(positions(vessel, t * deviation.speed_factor) - start,
                           deviation.course)
    if deviation.turn_at is not None:
        k = int(np.searchsorted(t, deviation.turn_at))
        if k < len(t):
            pivot = np.interp(deviation.turn_at, t, path[:, 0]), \
                np.interp(deviation.turn_at, t, path[:, 1])
            path[k:] = np.asarray(pivot) + _turned(path[k:] - np.asarray(pivot),
                                                   deviation.turn)
    path = path + np.asarray(deviation.offset)
    track = tuple((float(a), float(x), float(y)) for a, (x, y) in zip(t, path, strict=True))
    return replace(vessel, track=track)

"""Narrow channels and fairways (COLREGs Rule 9), as the planner and the verdict see them.

A fairway (:class:`~asvtraj.scenario.records.Fairway`) has an axis; at a point inside it the
*cross-section* is the chord of the polygon through the point square to the axis, and the
*centreline* the chord's middle, so a fairway that widens, narrows or lies off-centre has the
centreline it really has, not the axis through its centroid. Own ship runs *along* the
fairway where its course is within :data:`ALONG_DEG` of the axis (either way), and *crosses*
it otherwise.

* **Rule 9(a)**: a vessel proceeding along a narrow channel keeps as near its starboard
  outer limit as is safe and practicable. The front-end moves the route's stretches along a
  fairway onto the starboard half's middle (the quarter line; :func:`keep_to_starboard`),
  ramped in and out at :data:`RAMP_DEG` to the route, where the planner's disc is free
  there; the back-end holds each knot whose guess lies there in the starboard half by the
  hull's half beam (:func:`fairway_rows`, a half-plane a knot). Where the starboard half is
  narrower than the hull's beam, nothing is held, and the verdict says so.
* **Rule 9(d) and 10(c)**: a crossing is made as nearly as practicable at right angles; the
  front-end turns a crossing that is more oblique than :data:`SQUARE_DEG` square to the
  axis where the water is free (:func:`square_crossings`); the verdict measures the angle.
* **Rule 9(b)**: a vessel of less than 20 m (own ship, the planner's boats) shall not impede
  the passage of a vessel that can safely navigate only within the channel. A vessel
  *larger* than own ship inside a fairway is taken to be one (:func:`in_fairway`): own ship
  keeps out of its way whatever the encounter, so a stand-on role becomes a give-way one
  (:func:`fairway_role`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import Fairway, TrafficVessel
from asvtraj.scenario.tracks import STILL_SPEED, positions, velocities
from asvtraj.traffic.encounters import Encounter, EncounterKind

Array = NDArray[np.float64]
ALONG_DEG = 45.0  # a course within this of the axis (either way) runs along the fairway
SQUARE_DEG = 75.0  # a crossing at least this far from the axis is at right angles
RAMP_DEG = 30.0  # the route moves over to the starboard half at this angle to itself
# m: a knot is held no deeper into the starboard half than its guess less this (see
# fairway_rows), the room the optimiser keeps to smooth the route's corners
GUESS_SLACK = 1.0
# m: a knot whose guess crosses a fairway square to its axis stays within this of the guess
# along the axis, so the optimiser does not cut the crossing oblique again
CROSSING_BAND = 1.0
SAMPLE_M = 0.25  # m between the route's samples when finding its stretches in a fairway
# A vessel counts as in a fairway (Rule 9(b)) when its centre is inside it at the start or at
# the nominal closest approach; and as larger when it is longer than own ship by this share.
LARGER_SHARE = 1.0


@dataclass(frozen=True)
class FairwayFrame:
    """One fairway's geometry: its polygon, the axis (cos, sin) and the normal to port of
    it."""

    fairway: Fairway
    shape: shapely.Polygon
    axis: tuple[float, float]
    normal: tuple[float, float]

    @staticmethod
    def of(fairway: Fairway) -> FairwayFrame:
        c, s = math.cos(fairway.axis), math.sin(fairway.axis)
        return FairwayFrame(fairway, shapely.Polygon(fairway.polygon), (c, s), (-s, c))

    @property
    def name(self) -> str:
        return self.fairway.name

    def inside(self, points: ArrayLike) -> NDArray[np.bool_]:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.asarray(shapely.contains_xy(self.shape, p[:, 0], p[:, 1]), dtype=bool)

    def sections(self, points: ArrayLike) -> tuple[Array, Array]:
        """For each of ``points`` ((N, 2)) inside the fairway, its offset from the centreline
        (m, positive to port of the axis) and the half width of the cross-section there;
        NaN for a point outside."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        lateral, half = np.full(len(p), np.nan), np.full(len(p), np.nan)
        inside = self.inside(p)
        if not inside.any():
            return lateral, half
        x0, y0, x1, y1 = self.shape.bounds
        reach = 2.0 * math.hypot(x1 - x0, y1 - y0) + 1.0
        n = np.asarray(self.normal)
        q = p[inside]
        lines = shapely.linestrings(np.stack([q - reach * n, q + reach * n], axis=1))
        chords = shapely.intersection(lines, self.shape)
        e, w = np.full(len(q), np.nan), np.full(len(q), np.nan)
        for i, (point, chord) in enumerate(zip(q, chords, strict=True)):
            best = None
            for part in shapely.get_parts(chord):
                coords = shapely.get_coordinates(part)
                if len(coords) < 2:
                    continue
                s = (coords - point) @ n
                lo, hi = float(s.min()), float(s.max())
                gap = max(lo, -hi, 0.0)  # 0 when the piece holds the point
                if best is None or gap < best[0]:
                    best = (gap, lo, hi)
            if best is not None:
                e[i], w[i] = -0.5 * (best[1] + best[2]), 0.5 * (best[2] - best[1])
        lateral[inside], half[inside] = e, w
        return lateral, half

    def sense(self, courses: ArrayLike) -> Array:
        """+1 where a course (rad) runs with the axis, -1 against it."""
        c = np.asarray(courses, dtype=float)
        return np.where(np.cos(c - self.fairway.axis) >= 0.0, 1.0, -1.0)

    def along(self, courses: ArrayLike) -> NDArray[np.bool_]:
        """Whether each course (rad) runs along the fairway (within :data:`ALONG_DEG`)."""
        c = np.asarray(courses, dtype=float)
        return np.asarray(np.abs(np.cos(c - self.fairway.axis)) >=
                          math.cos(math.radians(ALONG_DEG)), dtype=bool)

    def starboard_offsets(self, points: ArrayLike, courses: ArrayLike) -> tuple[Array, Array]:
        """How far (m) each point lies into the starboard half for its course (< 0: on the
        port side of the centreline), and the half width there; NaN outside."""
        lateral, half = self.sections(points)
        return -self.sense(courses) * lateral, half

    def crossing_angle(self, entry: ArrayLike, exit_: ArrayLike) -> float:
        """The angle (deg, 0 to 90) between the course made good from ``entry`` to
        ``exit_`` and the axis: 90 is square across."""
        d = np.subtract(exit_, entry)
        norm = float(np.hypot(*d))
        if norm < 1e-9:
            return 90.0
        along = abs(float(d @ np.asarray(self.axis))) / norm
        return math.degrees(math.acos(min(1.0, along)))


def frames(fairways: Sequence[Fairway]) -> tuple[FairwayFrame, ...]:
    return tuple(FairwayFrame.of(f) for f in fairways)


def _courses(route: Array, s: Array) -> Array:
    """The course (rad) of the route's leg at each arc length ``s``."""
    cum = arc_lengths(route)
    d = np.diff(route, axis=0)
    leg = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(d) - 1)
    return np.asarray(np.arctan2(d[leg, 1], d[leg, 0]), dtype=float)


def _at(route: Array, s: ArrayLike) -> Array:
    cum = arc_lengths(route)
    s = np.asarray(s, dtype=float)
    return np.column_stack([np.interp(s, cum, route[:, 0]), np.interp(s, cum, route[:, 1])])


def stretches(route: Array, frame: FairwayFrame, along: bool
              ) -> list[tuple[float, float]]:
    """The arc-length intervals (m) of ``route`` inside the fairway with its course along
    it (``along``) or across it."""
    cum = arc_lengths(route)
    if cum[-1] <= 0.0:
        return []
    s = np.unique(np.concatenate([np.arange(0.0, cum[-1], SAMPLE_M), cum]))
    keep = frame.inside(_at(route, s)) & (frame.along(_courses(route, s)) == along)
    out, start = [], None
    for k, flag in enumerate(keep):
        if flag and start is None:
            start = k
        if (not flag or k == len(keep) - 1) and start is not None:
            end = k if flag else k - 1
            if end > start:
                out.append((float(s[start]), float(s[end])))
            start = None
    return out


@dataclass(frozen=True)
class RouteNote:
    """What the front-end did for one fairway: the stretches it moved onto the starboard half
    and the crossings it squared, and why it left others as they were."""

    fairway: str
    moved: int = 0
    squared: int = 0
    notes: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, object]:
        return {"fairway": self.fairway, "moved_to_starboard": self.moved,
                "crossings_squared": self.squared, "notes": list(self.notes)}


Free = Callable[[Array, Array], bool]  # whether the planner's disc may sail a straight piece


def _all_free(points: Array, free: Free) -> bool:
    return all(free(a, b) for a, b in zip(points[:-1], points[1:], strict=True))


def _splice(route: Array, s0: float, s1: float, middle: Array) -> Array:
    """``route`` with its stretch from arc ``s0`` to ``s1`` replaced by ``middle`` (which
    starts and ends on the route there)."""
    cum = arc_lengths(route)
    before = route[cum < s0 - 1e-9]
    after = route[cum > s1 + 1e-9]
    out = np.vstack([before, middle, after])
    keep = np.concatenate([[True], np.hypot(*np.diff(out, axis=0).T) > 1e-9])
    return np.asarray(out[keep], dtype=float)


def half_beam_room(half_width: ArrayLike, beam: float) -> NDArray[np.bool_]:
    """Whether a starboard half ``half_width`` m wide holds the hull's ``beam``."""
    return np.asarray(np.asarray(half_width, dtype=float) >= beam, dtype=bool)


def keep_to_starboard(route: Array, fairway_frames: Sequence[FairwayFrame], beam: float,
                      free: Free) -> tuple[Array, tuple[RouteNote, ...]]:
    """``route`` with each stretch along a fairway moved onto the starboard half's quarter
    line (or halfway there), ramped in and out at :data:`RAMP_DEG`, where the planner's
    disc is free along the moved piece; and what was done, fairway by fairway."""
    notes = []
    for frame in fairway_frames:
        moved, said = 0, []
        for s0, s1 in stretches(route, frame, along=True):
            s = np.unique(np.concatenate([np.arange(s0, s1, 1.0), [s1],
                                          arc_lengths(route)[(arc_lengths(route) > s0) &
                                                             (arc_lengths(route) < s1)]]))
            points, courses = _at(route, s), _courses(route, s)
            offset, half = frame.starboard_offsets(points, courses)
            if np.isnan(half).any():
                continue
            narrow = ~half_beam_room(half, beam)
            if narrow.all():
                said.append(f"the starboard half ({float(np.nanmin(half)):.2f} m) is "
                            f"narrower than the hull ({beam:.2f} m): left on the centreline")
                continue
            sense = frame.sense(courses)
            n = np.asarray(frame.normal)
            done = False
            for share in (0.5, 0.5 * (0.5 + 0.5 * beam / np.maximum(half, 1e-9))):
                target = share * half
                shift = np.where(narrow | (offset >= target), 0.0, target - offset)
                ramp = float(shift.max()) / math.tan(math.radians(RAMP_DEG))
                if s1 - s0 < 2.0 * ramp + 1e-6:
                    continue
                # ramped from nothing at both ends: the route's own ends stay put
                lift = np.minimum(1.0, np.minimum(s - s0, s1 - s) / max(ramp, 1e-9))
                new = points - (lift * shift * sense)[:, None] * n[None, :]
                line = shapely.simplify(shapely.LineString(new), 0.02)
                new = np.asarray(shapely.get_coordinates(line))
                if _all_free(new, free):
                    route = _splice(route, s0, s1, new)
                    moved += 1
                    done = True
                    break
            if not done and not narrow.all():
                said.append(f"a stretch of {s1 - s0:.0f} m along it stays where it was: the "
                            "starboard half is not free for the planner's disc there")
        notes.append(RouteNote(frame.name, moved, 0, tuple(said)))
    return route, tuple(notes)


def square_crossings(route: Array, fairway_frames: Sequence[FairwayFrame], pad: float,
                     free: Free, notes: Sequence[RouteNote]) -> tuple[Array, tuple[RouteNote,
                                                                                   ...]]:
    """``route`` with each crossing of a fairway more oblique than :data:`SQUARE_DEG` made
    square to its axis where the planner's disc is free: the route leaves its line ``pad``
    m (and the crossing's width) before the fairway, crosses along the normal through the
    crossing's middle, and rejoins as far beyond it."""
    out = []
    for frame, note in zip(fairway_frames, notes, strict=True):
        squared, said = 0, list(note.notes)
        for s0, s1 in stretches(route, frame, along=False):
            total = float(arc_lengths(route)[-1])
            a, b = _at(route, [s0, s1])
            angle = frame.crossing_angle(a, b)
            if angle >= SQUARE_DEG or s0 <= 1e-9 or s1 >= total - 1e-9:
                continue
            middle = _at(route, [0.5 * (s0 + s1)])[0]
            _, half = frame.sections(middle[None, :])
            if not np.isfinite(half[0]):
                continue
            lateral, _ = frame.sections(middle[None, :])
            n = np.asarray(frame.normal)
            centre = middle + float(lateral[0]) * (-n)  # the centreline's point there
            side = 1.0 if float((b - a) @ n) >= 0.0 else -1.0
            reach = float(half[0]) + pad
            enter, leave = centre - side * reach * n, centre + side * reach * n
            run = 2.0 * reach
            r0, r1 = max(0.0, s0 - run), min(total, s1 + run)
            piece = np.vstack([_at(route, [r0]), enter, leave, _at(route, [r1])])
            if not _all_free(piece, free):
                said.append(f"a crossing at {angle:.0f} deg stays as it was: the water "
                            "square across is not free for the planner's disc")
                continue
            trial = _splice(route, r0, r1, piece)
            after = [frame.crossing_angle(*_at(trial, [c0, c1]))
                     for c0, c1 in stretches(trial, frame, along=False)]
            if after and min(after) > angle and not stretches(trial, frame, along=True):
                route, squared = trial, squared + 1
        out.append(RouteNote(note.fairway, note.moved, squared, tuple(said)))
    return route, tuple(out)


@dataclass(frozen=True)
class FairwayRow:
    """One knot held in a fairway's starboard half: ``normal . (own centre - q) <= bound``
    (``normal`` to port of the course, ``q`` the centreline's point, ``bound`` minus the
    depth held into the starboard half: the hull's half beam, less on a ramp)."""

    knot: int
    normal: tuple[float, float]
    q: tuple[float, float]
    bound: float
    fairway: str
    kind: str = "starboard"  # starboard (Rule 9(a)) | square (a crossing held across)


def fairway_rows(fairway_frames: Sequence[FairwayFrame], knot_points: Array,
                 knot_courses: Array, beam: float) -> tuple[FairwayRow, ...]:
    """The starboard-half rows of one NLP window: at each knot whose guess (``knot_points``
    ((K, 2)), its route's course ``knot_courses`` (K,)) lies inside a fairway, running along
    it, where the starboard half holds the hull's beam and the front-end moved the route
    into it: the centre held half the beam into the starboard half, or (on the ramps onto
    it, where the guess is less than :data:`GUESS_SLACK` + half the beam in) the guess's
    own depth less GUESS_SLACK, so that a boat leaving a berth on the centreline from rest
    is not held to a sway it cannot make; nothing where the guess is shallower still. A knot
    whose guess crosses a fairway within :data:`SQUARE_DEG` of square is held within
    :data:`CROSSING_BAND` of its guess along the axis (two rows)."""
    rows: list[FairwayRow] = []
    for frame in fairway_frames:
        lateral, half = frame.sections(knot_points)
        sense = frame.sense(knot_courses)
        along = frame.along(knot_courses)
        n = np.asarray(frame.normal)
        square = np.abs(np.sin(knot_courses - frame.fairway.axis)) >= \
            math.sin(math.radians(SQUARE_DEG))
        for k in range(len(knot_points)):
            if np.isfinite(half[k]) and square[k]:  # a square crossing: held across
                a = np.asarray(frame.axis)
                g = (float(knot_points[k, 0]), float(knot_points[k, 1]))
                rows += [FairwayRow(k, (float(sign * a[0]), float(sign * a[1])), g,
                                    CROSSING_BAND, frame.name, "square")
                         for sign in (1.0, -1.0)]
                continue
            if not (np.isfinite(half[k]) and along[k]) or not half_beam_room(half[k], beam).all():
                continue
            into = min(0.5 * beam, -sense[k] * lateral[k] - GUESS_SLACK)
            if into < 0.0:
                continue  # the guess is not (well) in the starboard half: nothing held
            q = knot_points[k] + lateral[k] * (-n)
            normal = sense[k] * n
            rows.append(FairwayRow(k, (float(normal[0]), float(normal[1])),
                                   (float(q[0]), float(q[1])), -float(into), frame.name))
    return tuple(rows)


def in_fairway(vessel: TrafficVessel, own_length: float, encounter: Encounter,
               fairway_frames: Sequence[FairwayFrame], own_course: float,
               at: float = 0.0) -> str | None:
    """The fairway in which ``vessel`` is one own ship shall not impede (Rule 9(b)): it is
    longer than own ship, its centre lies inside the fairway at ``at`` (the plan's start) or
    at the nominal closest approach, and own ship (its ``own_course`` there, rad) is not
    running along the fairway as the vessel is (two vessels along a fairway pass each other
    each on its own starboard side, Rule 9(a): own ship impedes neither by keeping there);
    None if none."""
    if vessel.length <= LARGER_SHARE * own_length:
        return None
    times = [at, max(at, encounter.tcpa_s)]
    where = positions(vessel, times)
    w = velocities(vessel, times[1:])[0]
    course = math.atan2(w[1], w[0]) if float(np.hypot(*w)) >= STILL_SPEED else vessel.heading
    for frame in fairway_frames:
        both_along = bool(frame.along([own_course])[0]) and bool(frame.along([course])[0])
        if frame.inside(where).any() and not both_along:
            return frame.name
    return None


def fairway_role(encounter: Encounter, fairway: str | None) -> Encounter:
    """The encounter own ship plans by: where the vessel is in a fairway (Rule 9(b)), own
    ship gives way whatever the encounter: crossing stand-on becomes crossing give-way (do
    not cross ahead of it, Rule 15's zone); head-on, giving way and overtaking already have
    own ship keep out of the way, and a larger vessel overtaking own ship in the fairway is
    let by on own ship's port side, which keeping to the starboard half gives."""
    if fairway is None:
        return encounter
    kind = EncounterKind.CROSSING_GIVE_WAY if encounter.kind is \
        EncounterKind.CROSSING_STAND_ON else encounter.kind
    return replace(encounter, kind=kind, fairway=fairway, kind_by_rules=encounter.kind)

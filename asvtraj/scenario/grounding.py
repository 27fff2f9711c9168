"""Other vessels against the static world: where each one's predicted footprint lies on an
obstacle, and AIS predictions cut where they would ground.

Terms: a vessel is *on obstacles* while its footprint (``length`` x ``width`` along its
velocity, :mod:`asvtraj.scenario.tracks`) overlaps or touches a *hazard*: one of the
scenario's obstacles (land, piers, cuboids, cylinders, polygons: wherever it is met) or,
from the charts, water too shallow for the vessel. The charts' obstacles are made for own
ship's draught (:mod:`asvtraj.scenario.charts`); for another vessel its depth areas count by
its own *need*, its draught plus ``charts.under_keel_clearance`` against the charted depth
plus ``charts.water_level`` (the rule own ship's obstacles follow): water shallow for it but
not for own ship is a hazard of its own (no obstacle of the scenario, named by its depth),
and water shallow for own ship but deep enough for it is taken out of the charts' obstacles
(land stays, and whatever is charted outside the depth areas).

A vessel's draught is AIS's (message 5, ``Draft`` in MarineCadastre CSV) or the scenario's
``traffic[].draught``, else :data:`DRAUGHT_PER_LENGTH` times its length.

The check samples the footprint every :data:`SAMPLE_S` s from t = 0 to the vessel's
*horizon*, the track's knots among the samples: the horizon is where, at the constant
velocity after its last knot, the footprint has left the hazards' bounds for good (at most
:data:`HORIZON_S`; a still vessel's is its last knot). Every overlap that lasts longer than a
sample step is found (a 1 s crossing of a pier spans four samples), and its ends are
bisected to :data:`REFINE_S`. An overlap still going at the horizon goes on (its end is
inf): a vessel lying on a quay stays there. The overlap test is shapely's on the obstacles'
footprints, exact for polygons and cuboids (a cylinder's is a 64-gon inside it, 0.12 % of
its radius short).

AIS predictions (constant velocity from the last report, :mod:`asvtraj.scenario.ais`) are
cut where the footprint would first ground: the vessel is assumed to stop there, at its last
clear instant, and to hold its position, on its course (so that its footprint does not swing
onto the shore), rather than sail on as a ghost over land; the planner then keeps clear of
it where it stopped. Vessels the scenario gives are not changed, only warned about.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.geometry.obstacles import Obstacle
from asvtraj.scenario.charts import charted_feature
from asvtraj.scenario.records import DRAUGHT_PER_LENGTH, TrafficVessel
from asvtraj.scenario.tracks import STILL_SPEED, footprints, positions, speed, velocities

Array = NDArray[np.float64]
SAMPLE_S = 0.25  # s between samples of a footprint: overlaps longer than this are all found
REFINE_S = 0.01  # s: an overlap's ends are bisected to this
HORIZON_S = 3600.0  # s: the check covers at most the first hour (plans are minutes long)


def draught(vessel: TrafficVessel) -> float:
    """The vessel's draught (m): as given (AIS or the scenario), else (or where a file gave
    nonsense, <= 0) from its length."""
    given = vessel.draught
    return given if given is not None and given > 0.0 else DRAUGHT_PER_LENGTH * vessel.length


@dataclass(frozen=True)
class ChartWater:
    """What the charts say of depths, for other vessels: land, the depth areas ((polygon,
    charted depth + water level m)), own ship's need (m), the under-keel clearance (m) and how
    far the charts' obstacles reach beyond the charted shapes (m)."""

    land: shapely.Geometry | None
    depths: tuple[tuple[shapely.Geometry, float], ...]
    own_need: float
    clearance: float
    reach: float

    @classmethod
    def of(cls, record: Mapping[str, Any] | None, land: shapely.Geometry | None,
           depths: tuple[tuple[shapely.Geometry, float], ...]) -> ChartWater | None:
        """From the charts' ``summary.json`` record and depth areas (``Scenario.charts``,
        ``chart_land``, ``chart_depths``); None without charts."""
        if record is None:
            return None
        clearance = float(record["under_keel_clearance"])
        return cls(land, tuple(depths), float(record["draught"]) + clearance, clearance,
                   2.0 * float(record["simplify"]))


@dataclass(frozen=True)
class Hazard:
    """Something a vessel must not be on: ``obstacles[index]`` (None: charted water too
    shallow for it that is no obstacle for own ship), its region, and whether it is of the
    charts."""

    index: int | None
    region: shapely.Geometry
    charted: bool


@dataclass(frozen=True)
class Stretch:
    """A stretch of a vessel's predicted track on one hazard: from ``t0`` to ``t1`` s (inf: on
    to the end), and what is there (the charts' words, or "" for the scenario's own)."""

    index: int | None
    t0: float
    t1: float
    what: str

    @property
    def where(self) -> str:
        """``obstacles[3]``, ``obstacles[3] (land)`` or the charts' words alone."""
        if self.index is None:
            return self.what
        return f"obstacles[{self.index}]" + (f" ({self.what})" if self.what else "")


def need(vessel: TrafficVessel, water: ChartWater | None) -> float:
    """The least charted depth (m) ``vessel`` may sail over: its draught and the charts'
    under-keel clearance."""
    return draught(vessel) + (0.0 if water is None else water.clearance)


def hazards(needed: float, obstacles: tuple[Obstacle, ...],
            water: ChartWater | None) -> tuple[Hazard, ...]:
    """What a vessel that needs ``needed`` m of water must not be on (see the module
    docstring)."""
    out: list[Hazard] = []
    deep = None
    if water is not None and needed < water.own_need:
        deep = shapely.union_all([g for g, d in water.depths if d >= needed])
        if water.land is not None:
            deep = shapely.difference(deep, water.land)
    charted_regions = []
    for i, o in enumerate(obstacles):
        region = o.footprint()
        charted = water is not None and getattr(o, "label", "") == "chart"
        if charted:
            charted_regions.append(region)
            if deep is not None and not deep.is_empty:
                region = shapely.difference(region, deep)
        if not region.is_empty:
            out.append(Hazard(i, region, charted))
    if water is not None and needed > water.own_need:
        extra = shapely.union_all([g for g, d in water.depths if water.own_need <= d < needed])
        if charted_regions and not extra.is_empty:
            extra = shapely.difference(extra, shapely.union_all(charted_regions))
        if not extra.is_empty:
            out.append(Hazard(None, extra, True))
    return tuple(out)


def _horizon(vessel: TrafficVessel, bounds: tuple[float, float, float, float]) -> float:
    """Until when (s) the vessel must be checked: its last knot, or later while its constant
    velocity beyond it keeps the footprint within ``bounds`` (x0, y0, x1, y1), at most
    :data:`HORIZON_S`."""
    t_last = max(0.0, float(vessel.track[-1][0]))
    p, v = positions(vessel, [t_last])[0], velocities(vessel, [t_last])[0]
    r = 0.5 * math.hypot(vessel.length, vessel.width)
    lo, hi = np.array(bounds[:2]) - r, np.array(bounds[2:]) + r
    if math.hypot(*v) < STILL_SPEED:
        return min(t_last, HORIZON_S)
    enter, leave = 0.0, math.inf  # the slabs' common interval of s beyond t_last
    for k in range(2):
        if v[k] == 0.0:
            if not lo[k] <= p[k] <= hi[k]:
                leave = -1.0
            continue
        a, b = sorted(((lo[k] - p[k]) / v[k], (hi[k] - p[k]) / v[k]))
        enter, leave = max(enter, a), min(leave, b)
    return min(t_last + (leave if leave >= enter else 0.0), HORIZON_S)


def _meets(vessel: TrafficVessel, region: shapely.Geometry, t: float) -> bool:
    return bool(shapely.intersects(region, shapely.Polygon(footprints(vessel, [t])[0])))


def _edge(vessel: TrafficVessel, region: shapely.Geometry, t_off: float, t_on: float) -> float:
    """The first instant on ``region`` (within :data:`REFINE_S`) between a clear ``t_off`` and
    ``t_on`` (either order), by bisection."""
    while abs(t_on - t_off) > REFINE_S:
        mid = 0.5 * (t_off + t_on)
        if _meets(vessel, region, mid):
            t_on = mid
        else:
            t_off = mid
    return t_on


def stretches(vessel: TrafficVessel, found: tuple[Hazard, ...],
              water: ChartWater | None = None) -> tuple[Stretch, ...]:
    """Where ``vessel``'s predicted footprint lies on ``found`` (see the module docstring),
    in order of time."""
    if not found:
        return ()
    x0, y0, x1, y1 = shapely.total_bounds([h.region for h in found])
    horizon = _horizon(vessel, (x0, y0, x1, y1))
    times = np.asarray(vessel.track, dtype=float)[:, 0]
    t = np.union1d(np.arange(0.0, horizon, SAMPLE_S), times[(times > 0) & (times < horizon)])
    t = np.append(t, horizon) if not len(t) or t[-1] < horizon else t
    polys = shapely.polygons(footprints(vessel, t))
    sample, which = shapely.STRtree([h.region for h in found]).query(polys)  # boxes meet
    on = np.zeros((len(found), len(t)), dtype=bool)
    out = []
    for j, (h, row) in enumerate(zip(found, on, strict=True)):
        near = sample[which == j]
        if not len(near):
            continue
        shapely.prepare(h.region)
        row[near] = shapely.intersects(h.region, polys[near])
        if not row.any():
            continue
        change = np.flatnonzero(np.diff(row.astype(np.int8)))  # row[k] != row[k + 1]
        starts = [0] if row[0] else []
        starts += [int(k) + 1 for k in change if row[k + 1]]
        ends = [int(k) for k in change if row[k]] + ([len(t) - 1] if row[-1] else [])
        for a, b in zip(starts, ends, strict=True):
            t0 = float(t[a]) if a == 0 else _edge(vessel, h.region, float(t[a - 1]),
                                                   float(t[a]))
            t1 = math.inf if b == len(t) - 1 else _edge(vessel, h.region, float(t[b + 1]),
                                                         float(t[b]))
            out.append(Stretch(h.index, t0, t1, _words(vessel, h, t0, t1, water)))
    return tuple(sorted(out, key=lambda s: (s.t0, -1 if s.index is None else s.index)))


def _words(vessel: TrafficVessel, h: Hazard, t0: float, t1: float,
           water: ChartWater | None) -> str:
    """What is charted where the vessel is on ``h`` (mid-stretch), or "" off the charts."""
    if not h.charted or water is None:
        return ""
    mid = t0 if math.isinf(t1) else 0.5 * (t0 + t1)
    hull = shapely.Polygon(footprints(vessel, [mid])[0])
    return charted_feature(hull, None if h.index is None else water.land, water.depths,
                           need(vessel, water), water.reach)


def merged(found: tuple[Stretch, ...]) -> tuple[tuple[float, float], ...]:
    """The stretches' times as disjoint intervals (t0, t1), in order."""
    out: list[list[float]] = []
    for s in sorted(found, key=lambda s: s.t0):
        if out and s.t0 <= out[-1][1]:
            out[-1][1] = max(out[-1][1], s.t1)
        else:
            out.append([s.t0, s.t1])
    return tuple((a, b) for a, b in out)


def seconds(t: float) -> str:
    """A time for a message: ``120`` or ``12.5``."""
    return f"{t:.1f}".rstrip("0").rstrip(".")


def _during(found: list[Stretch]) -> str:
    parts = [f"from t = {seconds(s.t0)} s on" if math.isinf(s.t1) else
             f"from t = {seconds(s.t0)} s to {seconds(s.t1)} s" for s in found]
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def warnings(index: int, vessel: TrafficVessel, found: tuple[Stretch, ...]) -> list[str]:
    """One line per hazard the vessel is on: ``traffic[0] 'ferry' is on obstacles[3] from
    t = 120 s to 287 s``."""
    groups: dict[tuple[int | None, str], list[Stretch]] = {}
    for s in found:
        groups.setdefault((s.index, s.what), []).append(s)
    return [f"traffic[{index}] {vessel.name!r} is on {group[0].where} {_during(group)}"
            for group in groups.values()]


def stopped(vessel: TrafficVessel, t_stop: float) -> TrafficVessel:
    """``vessel`` sailing its track until ``t_stop`` s and holding its position from then on,
    its footprint on the course it had (not swung to its reported heading)."""
    v = velocities(vessel, [t_stop])[0]
    course = math.atan2(v[1], v[0]) if math.hypot(*v) >= STILL_SPEED else vessel.heading
    x0, y0 = positions(vessel, [0.0])[0]
    xs, ys = positions(vessel, [t_stop])[0]
    track = ((0.0, float(x0), float(y0)), (1.0, float(x0), float(y0))) if t_stop <= 0.0 else \
        ((0.0, float(x0), float(y0)), (t_stop, float(xs), float(ys)),
         (t_stop + 1.0, float(xs), float(ys)))
    return replace(vessel, track=track, heading=course)


def keep_afloat(vessels: tuple[TrafficVessel, ...], obstacles: tuple[Obstacle, ...],
                water: ChartWater | None) -> tuple[tuple[TrafficVessel, ...], tuple[str, ...]]:
    """Each vessel with where it is on obstacles (``on_obstacles``) and how it was predicted
    (``prediction``), an AIS vessel stopped where it would ground; and the warnings."""
    out, notes = [], []
    made: dict[float, tuple[Hazard, ...]] = {}  # by need: most AIS vessels share a size
    for i, vessel in enumerate(vessels):
        depth = need(vessel, water)
        if depth not in made:
            made[depth] = hazards(depth, obstacles, water)
        found = made[depth]
        on = stretches(vessel, found, water)
        ais = vessel.mmsi is not None
        prediction = "as given" if not ais else \
            "constant velocity from its last report" if speed(vessel) >= STILL_SPEED else \
            "still, at its last report"
        if ais and on and speed(vessel) >= STILL_SPEED:
            first = on[0]
            t_stop = max(0.0, first.t0 - REFINE_S)
            vessel = stopped(vessel, t_stop)
            x, y = positions(vessel, [t_stop])[0]
            if t_stop > 0.0:
                prediction = f"stops at t = {seconds(t_stop)} s, where it would ground on " \
                             f"{first.where}"
                notes.append(f"traffic[{i}] {vessel.name!r}: at its reported course and speed "
                             f"it would ground on {first.where} at t = {seconds(first.t0)} s; "
                             f"it is assumed to stop there, at ({x:.0f}, {y:.0f}) m, and to "
                             "hold its position")
            else:
                prediction = f"held still where its report places it, on {first.where}"
                notes.append(f"traffic[{i}] {vessel.name!r}: its report places it on "
                             f"{first.where} at t = 0 s, under way; it is assumed to hold its "
                             f"position there, at ({x:.0f}, {y:.0f}) m")
            on = stretches(vessel, found, water)
        notes += warnings(i, vessel, on)
        out.append(replace(vessel, on_obstacles=merged(on), prediction=prediction))
    return tuple(out), tuple(notes)


def summary_fields(vessel: TrafficVessel, t_end: float) -> dict[str, object]:
    """The vessel's ``on_obstacles`` (intervals within [0, ``t_end``]), ``draught`` (the one
    the check used) and ``prediction``, for ``summary.json``."""
    return {"on_obstacles": [[t0, min(t1, t_end)] for t0, t1 in vessel.on_obstacles
                             if t0 < t_end],
            "draught": draught(vessel), "prediction": vessel.prediction}

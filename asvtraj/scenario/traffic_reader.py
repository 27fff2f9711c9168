"""The scenario's other vessels: ``traffic`` (constant velocity or timed tracks),
``traffic_from`` (AIS recordings, :mod:`asvtraj.scenario.ais`), ``departure`` and
``colregs``, validated into :class:`~asvtraj.scenario.records.TrafficVessel` records.

Every problem is collected as (key path, message), the loader's way, so a file with three
mistakes hears of all three: a vessel needs a position (``x, y`` or ``lat, lon``) or a
``track``, not both; a track's times increase; names are unique; no vessel's footprint may
overlap own hull at the start (the plan would begin in a collision); ``traffic_from`` needs
the ``origin`` and the ``departure``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import shapely

from asvtraj.errors import ScenarioError
from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.ais import departure_time, read, vessels_at
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.paths import tidy
from asvtraj.scenario.records import ColregsSettings, Fairway, Pose, TrafficVessel
from asvtraj.scenario.schema import ColregsSpec, TrafficSpec
from asvtraj.scenario.tracks import footprints
from asvtraj.scenario.vessel import Vessel

Problems = list[tuple[str, str]]


def _vessel(spec: TrafficSpec, key: str, frame: LocalFrame | None,
            problems: Problems) -> TrafficVessel | None:
    """One ``traffic`` entry as a record, or None (and a problem) when it is not valid."""
    local = spec.x is not None or spec.y is not None
    geographic = spec.lat is not None or spec.lon is not None
    heading = math.radians(spec.heading_deg or 0.0)
    if spec.track is not None:
        if local or geographic or spec.speed is not None:
            problems.append((key, "give either a track or a position with heading_deg and "
                             "speed, not both"))
            return None
        times = [p.t for p in spec.track]
        bad = next((i for i in range(1, len(times)) if times[i] <= times[i - 1]), None)
        if bad is not None:
            problems.append((f"{key}.track[{bad}].t", f"{times[bad]:g} s does not come after "
                             f"the point before it ({times[bad - 1]:g} s): a track's times "
                             "must increase"))
            return None
        knots = tuple((float(p.t), float(p.x), float(p.y)) for p in spec.track)
        return TrafficVessel(spec.name, spec.length, spec.width, knots, heading,
                             draught=spec.draught)
    if local == geographic or (local and None in (spec.x, spec.y)) or \
            (geographic and None in (spec.lat, spec.lon)):
        problems.append((key, "give the vessel's position as x and y (metres) or lat and lon "
                         "(degrees, with an origin), or a track: [{t, x, y}, ...]"))
        return None
    if geographic:
        if frame is None:
            problems.append((key, "lat/lon needs the scenario's origin: add origin: {lat: .., "
                             "lon: ..} at the top level (or give x, y in metres)"))
            return None
        assert spec.lat is not None and spec.lon is not None  # checked above
        x, y = frame.point(spec.lat, spec.lon)
    else:
        assert spec.x is not None and spec.y is not None  # checked above
        x, y = float(spec.x), float(spec.y)
    speed = spec.speed or 0.0
    vx, vy = speed * math.cos(heading), speed * math.sin(heading)
    return TrafficVessel(spec.name, spec.length, spec.width,
                         ((0.0, x, y), (1.0, x + vx, y + vy)), heading, draught=spec.draught)


def read_traffic(specs: tuple[TrafficSpec, ...], files: tuple[str, ...],
                 departure: str | None, scenario_file: str, frame: LocalFrame | None,
                 area: Box, start: Pose, own: Vessel | None, problems: Problems,
                 line_of: Callable[[str], int | None]) -> tuple[tuple[TrafficVessel, ...],
                                           tuple[dict[str, object], ...], tuple[str, ...]]:
    """The vessels of ``traffic`` and ``traffic_from``, what each AIS file gave, and notes
    for the user (stale reports, skipped lines). Problems go to ``problems``."""
    vessels: list[TrafficVessel] = []
    for i, spec in enumerate(specs):
        v = _vessel(spec, f"traffic[{i}]", frame, problems)
        if v is not None:
            vessels.append(v)
    sources: tuple[dict[str, object], ...] = ()
    notes: tuple[str, ...] = ()
    if departure is not None:
        try:
            when = departure_time(departure, scenario_file, line=line_of("departure"))
        except ScenarioError as exc:
            problems.extend((p.key, p.message) for p in exc.problems)
            when = None
    if files:
        if frame is None:
            problems.append(("traffic_from", "AIS positions are in lat/lon: add origin: "
                             "{lat: .., lon: ..} at the top level to place them"))
        elif departure is None:
            problems.append(("traffic_from", "needs departure: the UTC time (ISO 8601, e.g. "
                             "2020-01-02T08:30:00Z) at which the plan starts, to choose each "
                             "vessel's last report before it"))
        elif when is not None and not problems:
            here = Path(scenario_file).parent
            recordings = []
            for k, name in enumerate(files):
                path = tidy(here / name)
                if not path.is_file():
                    problems.append((f"traffic_from[{k}]", f"{path} does not exist (paths "
                                     "are relative to the scenario file)"))
                    continue
                recordings.append(read(path))
            taken = vessels_at(recordings, when, frame,
                               (area.x_min, area.x_max, area.y_min, area.y_max))
            vessels.extend(taken.vessels)
            sources, notes = taken.summary, taken.notes
    names: dict[str, int] = {}
    for i, v in enumerate(vessels):
        if v.name in names:
            problems.append((f"traffic[{min(i, len(specs) - 1)}].name" if i < len(specs)
                             else "traffic_from", f"two vessels are called {v.name!r}; "
                             "give each its own name"))
        names.setdefault(v.name, i)
    if own is not None and math.isfinite(start.x):
        mine = shapely.Polygon(hull_corners([[start.x, start.y, start.heading]], own.length,
                                            own.width)[0])
        for i, v in enumerate(vessels):
            theirs = shapely.Polygon(footprints(v, [0.0])[0])
            if mine.intersects(theirs):
                key = f"traffic[{i}]" if i < len(specs) else "traffic_from"
                problems.append((key, f"{v.name} overlaps own hull at the start at t = 0: "
                                 "move the vessel or the start"))
    return tuple(vessels), sources, notes


def colregs_settings(spec: ColregsSpec, fairways: tuple[Fairway, ...] = ()) -> ColregsSettings:
    """``colregs:`` as a record, with its fairways as read
    (:func:`asvtraj.scenario.fairway_reader.read_fairways`)."""
    given: float | str | None = spec.safety_distance  # its default, "auto", is not validated
    return ColregsSettings(rules=spec.rules,
                           safety_distance=None if given in (None, "auto") else float(given),
                           fairways=fairways)

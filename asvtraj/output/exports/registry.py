"""Exports a finished run folder into the formats autopilots, ground stations and ROS read.

Everything is read back from the run's own files (``trajectory.csv`` and ``summary.json``),
so ``asvtraj export RUN_DIR`` gives exactly what ``asvtraj plan --export`` gave:

=========== ======================= ===========================================================
format      file                    what
=========== ======================= ===========================================================
ardupilot   ``mission.waypoints``   QGC WPL 110: home, NAV_WAYPOINT items in frame 3 (global,
                                    relative altitude 0), a speed change before each leg
                                    whose planned speed changes, optional hold at the goal
                                    (ArduPilot Rover in boat mode; PX4; MAVProxy)
qgc         ``mission.plan``        QGroundControl's JSON plan: the same mission, the area as
                                    an inclusion fence and every obstacle as an exclusion
                                    polygon or circle
gpx         ``route.gpx``           GPX 1.1: a route of the mission's waypoints and a track of
                                    the trajectory with times
geojson     ``trajectory.geojson``  RFC 7946: the trajectory (times and speeds as
                                    properties), mission waypoints, junctions, corridors,
                                    obstacles and the area
ros2        ``path.yaml``           a ``nav_msgs/msg/Path`` message in frame ``map`` (x east,
                                    y north: REP 103's ENU), for ``ros2 topic pub``
moos        ``moos.bhv``            a MOOS-IvP ``BHV_Waypoint`` block in local metres
=========== ======================= ===========================================================

The first four are geographic: they need the scenario's ``origin``. ``ros2`` and ``moos``
are in local metres (the scenario's frame, which is MOOS's local grid when its
``LatOrigin``/``LongOrigin`` are the scenario's origin).

Each format is one function of :class:`~asvtraj.output.exports.runs.RunFiles` in the module of
its family (:mod:`~asvtraj.output.exports.mavlink`, :mod:`~asvtraj.output.exports.gis`,
:mod:`~asvtraj.output.exports.robotics`) and one row of :data:`FORMATS` here: a new format is
a function and a row.
"""

from __future__ import annotations

import json
import math
import os
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from asvtraj.output.exports.gis import geojson, gpx
from asvtraj.output.exports.mavlink import ardupilot, qgc
from asvtraj.output.exports.robotics import moos, ros2
from asvtraj.output.exports.runs import ExportError, RunFiles, departure_time, resampled_rows
from asvtraj.output.run_files import write_rows


@dataclass(frozen=True)
class Options:
    """What the exports are asked beyond the run: the hold at the goal, and the departure
    the times start at (None: the run's own, the scenario's ``departure``, if it has one)."""

    hold_s: float = 0.0
    departure: str | None = None

    def departure_of(self, run: RunFiles) -> str | None:
        return self.departure if self.departure is not None else run.departure


# format -> (the file it writes, how it is made from the run's files)
FORMATS: dict[str, tuple[str, Callable[[RunFiles, Options], str]]] = {
    "ardupilot": ("mission.waypoints", lambda run, o: ardupilot(run, o.hold_s)),
    "qgc": ("mission.plan", lambda run, o: qgc(run, o.hold_s)),
    "gpx": ("route.gpx", lambda run, o: gpx(run, o.departure_of(run))),
    "geojson": ("trajectory.geojson", lambda run, o: geojson(run, o.departure_of(run))),
    "ros2": ("path.yaml", lambda run, o: ros2(run, departure=o.departure_of(run))),
    "moos": ("moos.bhv", lambda run, o: moos(run)),
}
FILES = {name: file for name, (file, _) in FORMATS.items()}
GEOGRAPHIC = ("ardupilot", "qgc", "gpx", "geojson")  # these need the scenario's origin


def parse_formats(text: str) -> tuple[str, ...]:
    """``"gpx,ros2"`` -> ``("gpx", "ros2")``; ``all`` is every format. Unknown names raise."""
    names = [n.strip().lower() for n in text.split(",") if n.strip()]
    if names == ["all"]:
        return tuple(FILES)
    unknown = [n for n in names if n not in FILES]
    if unknown or not names:
        raise ExportError(f"unknown export format {', '.join(unknown) or repr(text)}; use one "
                          f"or more of {', '.join(FILES)} (comma-separated), or all")
    return tuple(dict.fromkeys(names))


def allowed_formats(folder: Path) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The formats a run folder can be exported to, and those it cannot (the geographic ones,
    when its scenario has no origin): what ``asvtraj export`` writes by default."""
    try:
        summary = json.loads((Path(folder) / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return tuple(FORMATS), ()  # export_run then says what is wrong with the folder
    if summary.get("origin") is not None:
        return tuple(FORMATS), ()
    return (tuple(f for f in FORMATS if f not in GEOGRAPHIC),
            tuple(f for f in FORMATS if f in GEOGRAPHIC))


def require_origin(formats: Sequence[str], has_origin: bool, where: str) -> None:
    """Refuse, before anything is planned or written, geographic formats for a scenario
    without an origin (``where`` names the scenario file or the run folder)."""
    missing = [f for f in formats if f in GEOGRAPHIC]
    if missing and not has_origin:
        verb = "needs" if len(missing) == 1 else "need"
        raise ExportError(f"{where}: {', '.join(missing)} {verb} the scenario's origin: add "
                          "origin: {lat: .., lon: ..} (ros2 and moos work in local metres "
                          "without one)")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def check_mission_tolerance(tolerance: float | None) -> None:
    """Refuse a mission tolerance that is not a positive number of metres."""
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0.0):
        raise ExportError(f"--mission-tolerance must be a positive distance in metres, got "
                          f"{tolerance:g}")


def export_run(folder: Path, formats: Sequence[str], dt: float | None = None,
               hold_s: float = 0.0, departure: str | None = None,
               mission_tolerance: float | None = None) -> list[Path]:
    """Write ``formats`` (and, with ``dt``, ``trajectory_resampled.csv``) into the objective's
    ``folder``; return the files written. Times start at ``departure`` (ISO 8601 UTC; None:
    the scenario's, which ``summary.json`` keeps; without one, GPX counts from 1970 and the
    others from 0 s); the mission's legs keep within ``mission_tolerance`` (m; None: the
    default, :func:`~asvtraj.output.exports.missions.mission_tolerance`) of the path."""
    check_mission_tolerance(mission_tolerance)
    run = RunFiles.read(folder, mission_tolerance)
    require_origin(formats, run.frame is not None, str(folder))
    if dt is not None and not 0.0 < dt <= 60.0:
        raise ExportError(f"--dt must be in (0, 60] s, got {dt:g}")
    if departure is not None:
        departure_time(departure)  # refused before anything is built
    options = Options(hold_s, departure)
    # Everything is built before anything is written.
    texts = {FORMATS[f][0]: FORMATS[f][1](run, options) for f in formats}
    written = []
    for name, text in texts.items():
        _write_atomic(folder / name, text)
        written.append(folder / name)
    if dt is not None:
        path = folder / "trajectory_resampled.csv"
        tmp = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
        write_rows(resampled_rows(run.trajectory, dt), tmp, run.frame)
        os.replace(tmp, path)
        written.append(path)
    return written

"""Exports a finished run folder into the formats autopilots, ground stations and ROS read.

Everything is read back from the run's own files (``trajectory.csv`` and ``summary.json``),
so ``asvtraj export RUN_DIR`` gives exactly what ``asvtraj plan --export`` gave:

=========== ======================= ===========================================================
format      file                    what
=========== ======================= ===========================================================
ardupilot   ``mission.waypoints``   QGC WPL 110: home, a speed change, NAV_WAYPOINT items in
                                    frame 3 (global, relative altitude 0), optional hold at
                                    the goal (ArduPilot Rover in boat mode; PX4; MAVProxy)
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

**Mission waypoints** come from the trajectory, not from the front-end's few waypoints: the
planned centre path is simplified (Douglas-Peucker, shapely) so that the straight legs
between consecutive waypoints stay within :data:`WAYPOINT_TOLERANCE` of it, and a leg
longer than :data:`WAYPOINT_SPACING` is split evenly. Each carries the planned speed over
its leg.

``--dt`` also writes ``trajectory_resampled.csv``: the trajectory at a fixed time step, by
the trapezoidal scheme's own interpolation (quadratic states, linear thrusts).
"""

from __future__ import annotations

import csv
import json
import math
import os
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from functools import cached_property
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.errors import UsageError
from asvtraj.geo import LocalFrame
from asvtraj.report import CSV_HEADER, write_rows
from asvtraj.trajectory import SegmentTrajectory, Trajectory

FILES = {"ardupilot": "mission.waypoints", "qgc": "mission.plan", "gpx": "route.gpx",
         "geojson": "trajectory.geojson", "ros2": "path.yaml", "moos": "moos.bhv"}
GEOGRAPHIC = ("ardupilot", "qgc", "gpx", "geojson")
WAYPOINT_TOLERANCE = 0.10  # m, largest distance of the planned path from the mission's legs
WAYPOINT_SPACING = 10.0  # m, longest mission leg
ACCEPTANCE_RADIUS = 0.5  # m, NAV_WAYPOINT param2 and MOOS capture_radius
CIRCLE_SIDES = 36  # a cylinder as a polygon where a format has no circle
DEFAULT_DEPARTURE = "1970-01-01T00:00:00Z"  # GPX times count from here unless told
MAV_CMD_NAV_WAYPOINT, MAV_CMD_DO_CHANGE_SPEED = 16, 178
MAV_FRAME_GLOBAL, MAV_FRAME_MISSION, MAV_FRAME_GLOBAL_RELATIVE_ALT = 0, 2, 3
MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_TYPE_SURFACE_BOAT = 3, 11


class ExportError(UsageError):
    """An export that cannot be written as asked (no origin, no trajectory, bad format)."""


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


def require_origin(formats: Sequence[str], has_origin: bool, where: str) -> None:
    """Refuse, before anything is planned or written, geographic formats for a scenario
    without an origin (``where`` names the scenario file or the run folder)."""
    missing = [f for f in formats if f in GEOGRAPHIC]
    if missing and not has_origin:
        verb = "needs" if len(missing) == 1 else "need"
        raise ExportError(f"{where}: {', '.join(missing)} {verb} the scenario's origin: add "
                          "origin: {lat: .., lon: ..} (ros2 and moos work in local metres "
                          "without one)")


@dataclass(frozen=True)
class RunFiles:
    """What a successful run folder holds, read back from its files."""

    folder: Path
    summary: dict
    trajectory: Trajectory
    frame: LocalFrame | None

    @property
    def name(self) -> str:
        return f"{self.summary['scenario']}_{self.summary['objective']}"

    @staticmethod
    def read(folder: Path) -> RunFiles:
        folder = Path(folder)
        summary_path = folder / "summary.json"
        if not summary_path.is_file():
            raise ExportError(f"{folder}: no summary.json; give an objective's folder "
                              "(DIR/<scenario>/<objective>) written by asvtraj plan")
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        if not (folder / "trajectory.csv").is_file():
            raise ExportError(f"{folder}: no trajectory.csv (status {summary.get('status')}: "
                              f"{summary.get('reason') or 'no verified trajectory'}); "
                              "there is nothing to export")
        origin = summary.get("origin")
        frame = None if origin is None else LocalFrame(origin["lat"], origin["lon"])
        current = (summary.get("environment") or {}).get("current_vector") or (0.0, 0.0)
        trajectory = read_trajectory(folder / "trajectory.csv", current)
        return RunFiles(folder, summary, trajectory, frame)

    @cached_property
    def mission(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:func:`mission_waypoints` of the trajectory, shared by every format."""
        return mission_waypoints(self.trajectory)

    @cached_property
    def knots(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:func:`_unique_knots` of the trajectory, shared by every format."""
        return _unique_knots(self.trajectory)

    def geographic(self, x: NDArray[np.float64], y: NDArray[np.float64]
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if self.frame is None:
            raise ExportError("geographic formats need the scenario's origin: add "
                              "origin: {lat: .., lon: ..} to the scenario and plan again")
        return self.frame.to_geodetic(x, y)


def read_trajectory(path: Path, current: Sequence[float] = (0.0, 0.0)) -> Trajectory:
    """The :class:`Trajectory` of a ``trajectory.csv``: the knots and, for the quadratic
    interpolation, the state derivatives (position rates from the velocities, plus the
    planner's current when there was one; accelerations from their columns)."""
    with path.open(encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    col = {name: header.index(name) for name in CSV_HEADER}
    data = np.array([[float(r[col[n]]) for n in CSV_HEADER] for r in rows[1:]])
    segments = []
    for number in np.unique(data[:, 0]):
        d = data[data[:, 0] == number]
        x = d[:, 2:8]
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        xdot = np.column_stack([c * x[:, 3] - s * x[:, 4] + current[0],
                                s * x[:, 3] + c * x[:, 4] + current[1], x[:, 5], d[:, 8:11]])
        segments.append(SegmentTrajectory(d[:, 1], x, d[:, 13:15], xdot, d[:, 11:13]))
    return Trajectory(tuple(segments))


def mission_waypoints(trajectory: Trajectory, tolerance: float = WAYPOINT_TOLERANCE,
                      spacing: float = WAYPOINT_SPACING) -> tuple[NDArray[np.float64],
                                                                   NDArray[np.float64]]:
    """(K, 2) positions and (K,) planned speeds (m/s, over the leg into each; the first is
    the first leg's) of the mission: see the module docstring."""
    t, x, _, _ = trajectory.dense(10)
    path = shapely.LineString(x[:, :2])
    kept = np.asarray(path.simplify(tolerance, preserve_topology=False).coords)
    # Where each kept vertex lies along the path, for the time between them.
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(x[:, :2], axis=0),
                                                            axis=1))])
    s_kept = np.array([path.project(shapely.Point(p)) for p in kept])
    points, speeds = [kept[0]], []
    for a, b, sa, sb in zip(kept[:-1], kept[1:], s_kept[:-1], s_kept[1:], strict=True):
        pieces = max(1, math.ceil(math.dist(a, b) / spacing - 1e-9))
        ta, tb = np.interp([sa, sb], along, t)
        speed = (sb - sa) / (tb - ta) if tb > ta else 0.0
        for k in range(1, pieces + 1):
            points.append(a + (b - a) * k / pieces)
            speeds.append(speed)
    speeds.insert(0, speeds[0] if speeds else 0.0)
    return np.array(points), np.array(speeds)


def _cruise(speeds: NDArray[np.float64]) -> float:
    return float(np.median(speeds[1:])) if len(speeds) > 1 else float(speeds[0])


# -- the formats ------------------------------------------------------------------------------


def ardupilot(run: RunFiles, hold_s: float = 0.0) -> str:
    """QGC WPL 110 (mavlink.io/en/file_formats): tab-separated, lat/lon to 1e-8 deg."""
    points, speeds = run.mission
    lat, lon = run.geographic(points[:, 0], points[:, 1])
    lines = ["QGC WPL 110"]

    def item(index: int, current: int, frame: int, command: int, params: Sequence[float],
             la: float, lo: float) -> str:
        fields = [index, current, frame, command, *params, f"{la:.9f}", f"{lo:.9f}", 0, 1]
        return "\t".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in fields)

    lines.append(item(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, (0.0, 0.0, 0.0, 0.0),
                      lat[0], lon[0]))  # home: the start
    lines.append(item(1, 0, MAV_FRAME_MISSION, MAV_CMD_DO_CHANGE_SPEED,
                      (1.0, round(_cruise(speeds), 3), -1.0, 0.0), 0.0, 0.0))
    for k in range(1, len(points)):
        hold = hold_s if k == len(points) - 1 else 0.0
        lines.append(item(k + 1, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, MAV_CMD_NAV_WAYPOINT,
                          (float(hold), ACCEPTANCE_RADIUS, 0.0, 0.0), lat[k], lon[k]))
    return "\n".join(lines) + "\n"


def _obstacle_rings(obstacle: dict) -> list[NDArray[np.float64]]:
    """Exterior ring (first) and holes of an obstacle from summary.json, local metres."""
    kind = obstacle["type"]
    if kind == "cylinder":
        theta = np.linspace(0.0, 2.0 * math.pi, CIRCLE_SIDES, endpoint=False)
        c, r = obstacle["center"], obstacle["radius"]
        return [np.column_stack([c[0] + r * np.cos(theta), c[1] + r * np.sin(theta)])]
    if kind == "cuboid":
        (cx, cy), (sx, sy) = obstacle["center"], obstacle["size"]
        a = math.radians(obstacle.get("yaw_deg", 0.0))
        local = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]]) * (sx, sy)
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        return [local @ rot.T + (cx, cy)]
    return [np.asarray(obstacle["points"], dtype=float),
            *(np.asarray(h, dtype=float) for h in obstacle.get("holes", []))]


def _area_ring(area: dict) -> NDArray[np.float64]:
    x0, x1, y0, y1 = area["x_min"], area["x_max"], area["y_min"], area["y_max"]
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def qgc(run: RunFiles, hold_s: float = 0.0) -> str:
    """QGroundControl's plan file (docs.qgroundcontrol.com, "Plan File Format")."""
    points, speeds = run.mission
    lat, lon = run.geographic(points[:, 0], points[:, 1])

    def simple(jump: int, command: int, frame: int, params: list) -> dict:
        return {"AMSLAltAboveTerrain": None, "Altitude": 0, "AltitudeMode": 1,
                "autoContinue": True, "command": command, "doJumpId": jump, "frame": frame,
                "params": params, "type": "SimpleItem"}

    items = [simple(1, MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_MISSION,
                    [1, round(_cruise(speeds), 3), -1, 0, 0, 0, 0])]
    for k in range(1, len(points)):
        hold = hold_s if k == len(points) - 1 else 0
        items.append(simple(k + 1, MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                            [hold, ACCEPTANCE_RADIUS, 0, None, round(float(lat[k]), 9),
                             round(float(lon[k]), 9), 0]))

    def ring(xy: NDArray[np.float64]) -> list[list[float]]:
        la, lo = run.geographic(xy[:, 0], xy[:, 1])
        return [[round(float(a), 9), round(float(b), 9)] for a, b in zip(la, lo, strict=True)]

    polygons = [{"inclusion": True, "polygon": ring(_area_ring(run.summary["area"])),
                 "version": 1}]
    circles = []
    for o in run.summary.get("obstacles", []):
        if o["type"] == "cylinder":
            la, lo = run.geographic(np.array([o["center"][0]]), np.array([o["center"][1]]))
            circles.append({"circle": {"center": [round(float(la[0]), 9),
                                                  round(float(lo[0]), 9)],
                                       "radius": o["radius"]},
                            "inclusion": False, "version": 1})
        else:  # a fence polygon has no holes: the exterior is the conservative one
            polygons.append({"inclusion": False, "polygon": ring(_obstacle_rings(o)[0]),
                             "version": 1})
    plan = {"fileType": "Plan", "groundStation": "asvtraj", "version": 1,
            "mission": {"cruiseSpeed": round(_cruise(speeds), 3), "firmwareType":
                        MAV_AUTOPILOT_ARDUPILOTMEGA, "globalPlanAltitudeMode": 1,
                        "hoverSpeed": round(_cruise(speeds), 3), "items": items,
                        "plannedHomePosition": [round(float(lat[0]), 9),
                                                round(float(lon[0]), 9), 0],
                        "vehicleType": MAV_TYPE_SURFACE_BOAT, "version": 2},
            "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
            "rallyPoints": {"points": [], "version": 2}}
    return json.dumps(plan, indent=2) + "\n"


def _iso(departure: datetime, t: float) -> str:
    return (departure + timedelta(seconds=float(t))).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


def _departure(text: str) -> datetime:
    try:
        when = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise ExportError(f"departure {text!r} is not an ISO 8601 time; write e.g. "
                          "2026-06-01T08:00:00Z") from None
    return when.astimezone(UTC) if when.tzinfo else when.replace(tzinfo=UTC)


def _unique_knots(trajectory: Trajectory) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Knot times and states, each junction once."""
    _, t, x, _, _, _ = trajectory.knots()
    keep = np.concatenate([[True], np.diff(t) > 1e-12])
    return t[keep], x[keep]


def gpx(run: RunFiles, departure: str = DEFAULT_DEPARTURE) -> str:
    """GPX 1.1 (topografix.com/GPX/1/1): ``rte`` of the mission, ``trk`` of the knots."""
    when = _departure(departure)
    points, _ = run.mission
    lat, lon = run.geographic(points[:, 0], points[:, 1])
    t, x = run.knots
    tlat, tlon = run.geographic(x[:, 0], x[:, 1])
    name = escape(run.name)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<gpx version="1.1" creator="asvtraj" xmlns="http://www.topografix.com/GPX/1/1">',
           f"  <metadata><name>{name}</name><time>{_iso(when, 0.0)}</time></metadata>",
           f"  <rte><name>{name}</name>"]
    out += [f'    <rtept lat="{a:.9f}" lon="{b:.9f}"><name>WP{k}</name></rtept>'
            for k, (a, b) in enumerate(zip(lat, lon, strict=True))]
    out += ["  </rte>", f"  <trk><name>{name}</name><trkseg>"]
    out += [f'    <trkpt lat="{a:.9f}" lon="{b:.9f}"><time>{_iso(when, tk)}</time></trkpt>'
            for a, b, tk in zip(tlat, tlon, t, strict=True)]
    out += ["  </trkseg></trk>", "</gpx>"]
    return "\n".join(out) + "\n"


def geojson(run: RunFiles) -> str:
    """An RFC 7946 FeatureCollection (lon, lat order; exterior rings anticlockwise)."""
    t, x = run.knots

    def coords(xy: NDArray[np.float64]) -> list[list[float]]:
        la, lo = run.geographic(xy[:, 0], xy[:, 1])
        return [[round(float(b), 9), round(float(a), 9)] for a, b in zip(la, lo, strict=True)]

    def polygon(rings: list[NDArray[np.float64]]) -> dict:
        out = []
        for k, ring in enumerate(rings):
            oriented = shapely.LinearRing(ring)
            if oriented.is_ccw != (k == 0):  # exterior anticlockwise, holes clockwise
                ring = ring[::-1]
            closed = coords(ring)
            out.append(closed + closed[:1])
        return {"type": "Polygon", "coordinates": out}

    def feature(geometry: dict, **properties: object) -> dict:
        return {"type": "Feature", "geometry": geometry, "properties": properties}

    speed = np.hypot(x[:, 3], x[:, 4])
    features = [feature({"type": "LineString", "coordinates": coords(x[:, :2])},
                        kind="trajectory", scenario=run.summary["scenario"],
                        objective=run.summary["objective"],
                        times_s=[round(float(v), 4) for v in t],
                        speeds_m_s=[round(float(v), 4) for v in speed],
                        headings_deg=[round(math.degrees(float(v)), 3) for v in x[:, 2]])]
    points, speeds = run.mission
    for k, (p, v) in enumerate(zip(points, speeds, strict=True)):
        features.append(feature({"type": "Point", "coordinates": coords(p[None, :])[0]},
                                kind="mission_waypoint", index=k, speed_m_s=round(float(v), 4)))
    for k, p in enumerate(run.summary.get("waypoints", [])):
        features.append(feature({"type": "Point", "coordinates":
                                 coords(np.array([p], dtype=float))[0]}, kind="junction",
                                index=k))
    for k, c in enumerate(run.summary.get("corridors", [])):
        features.append(feature(polygon([_area_ring(c)]), kind="corridor", segment=k + 1))
    for k, o in enumerate(run.summary.get("obstacles", [])):
        extra = {"radius": o["radius"]} if o["type"] == "cylinder" else {}
        features.append(feature(polygon(_obstacle_rings(o)), kind="obstacle", index=k,
                                shape=o["type"], **extra))
    features.append(feature(polygon([_area_ring(run.summary["area"])]), kind="area"))
    return json.dumps({"type": "FeatureCollection", "features": features}) + "\n"


def ros2(run: RunFiles, frame_id: str = "map") -> str:
    """A ``nav_msgs/msg/Path`` as YAML (the form ``ros2 topic pub`` and ``ros2 bag`` take):
    header, then one stamped pose per knot, the heading as a quaternion about z."""
    t, x = run.knots

    def stamp(seconds: float) -> str:
        sec = math.floor(seconds)
        return f"{{sec: {sec}, nanosec: {round((seconds - sec) * 1e9) % 1_000_000_000}}}"

    lines = ["header:", f"  stamp: {stamp(0.0)}", f"  frame_id: {frame_id}", "poses:"]
    for tk, s in zip(t, x, strict=True):
        half = 0.5 * float(s[2])
        lines += ["- header:", f"    stamp: {stamp(float(tk))}", f"    frame_id: {frame_id}",
                  "  pose:", f"    position: {{x: {s[0]:.6f}, y: {s[1]:.6f}, z: 0.0}}",
                  f"    orientation: {{x: 0.0, y: 0.0, z: {math.sin(half):.9f}, "
                  f"w: {math.cos(half):.9f}}}"]
    return "\n".join(lines) + "\n"


def moos(run: RunFiles) -> str:
    """A MOOS-IvP ``BHV_Waypoint`` block (pHelmIvP), local metres, one cruise speed."""
    points, speeds = run.mission
    pts = ":".join(f"{p[0]:.2f},{p[1]:.2f}" for p in points[1:])
    origin = run.summary.get("origin")
    where = (f"// LatOrigin = {origin['lat']}, LongOrigin = {origin['lon']} in your .moos file"
             if origin else "// local metres of the scenario's frame (x east, y north)")
    return "\n".join([
        f"// asvtraj: {run.summary['scenario']}, {run.summary['objective']}", where,
        "Behavior = BHV_Waypoint", "{",
        f"  name           = asvtraj_{run.summary['objective']}",
        "  pwt            = 100", "  condition      = DEPLOY = true",
        "  endflag        = RETURN = false",
        f"  speed          = {_cruise(speeds):.2f}",
        f"  capture_radius = {ACCEPTANCE_RADIUS:g}",
        f"  slip_radius    = {4 * ACCEPTANCE_RADIUS:g}",
        f"  points         = {pts}", "  repeat         = 0", "}"]) + "\n"


def resampled_rows(trajectory: Trajectory, dt: float) -> list[list[object]]:
    """``trajectory.csv``'s rows at times 0, dt, 2 dt, ... and the end."""
    t = np.arange(trajectory.t_start, trajectory.t_end, dt)
    t = np.append(t, trajectory.t_end) if trajectory.t_end - t[-1] > 1e-9 else t
    x, F, tau = trajectory.sample(t)  # noqa: N806
    ends = np.array([s.t[-1] for s in trajectory.segments])
    segment = np.minimum(np.searchsorted(ends, t - 1e-12, side="left"),
                         len(ends) - 1) + 1
    nu_dot = np.empty((len(t), 3))
    for i, seg in enumerate(trajectory.segments):
        mask = segment == i + 1
        if mask.any():  # accelerations are linear between knots, like the thrusts
            for j in range(3):
                nu_dot[mask, j] = np.interp(t[mask], seg.t, seg.nu_dot[:, j])
    return [[int(segment[k]), t[k], *x[k], *nu_dot[k], *tau[k], *F[k]] for k in range(len(t))]


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def export_run(folder: Path, formats: Sequence[str], dt: float | None = None,
               hold_s: float = 0.0, departure: str = DEFAULT_DEPARTURE) -> list[Path]:
    """Write ``formats`` (and, with ``dt``, ``trajectory_resampled.csv``) into the objective's
    ``folder``; return the files written."""
    run = RunFiles.read(folder)
    require_origin(formats, run.frame is not None, str(folder))
    if dt is not None and not 0.0 < dt <= 60.0:
        raise ExportError(f"--dt must be in (0, 60] s, got {dt:g}")
    makers = {"ardupilot": lambda: ardupilot(run, hold_s), "qgc": lambda: qgc(run, hold_s),
              "gpx": lambda: gpx(run, departure), "geojson": lambda: geojson(run),
              "ros2": lambda: ros2(run), "moos": lambda: moos(run)}
    texts = {FILES[f]: makers[f]() for f in formats}  # everything built before anything is written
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

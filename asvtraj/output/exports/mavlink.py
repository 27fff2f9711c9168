"""Missions for MAVLink autopilots: ArduPilot's QGC WPL 110 text (``mission.waypoints``) and
QGroundControl's JSON plan (``mission.plan``) with the area and obstacles as fences
(mavlink/mavlink-devguide ``file_formats``; ArduPilot/pymavlink ``mavwp.py``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from asvtraj.output.exports.missions import ACCEPTANCE_RADIUS, cruise_speed
from asvtraj.output.exports.runs import RunFiles, area_ring, obstacle_rings

MAV_CMD_NAV_WAYPOINT, MAV_CMD_DO_CHANGE_SPEED = 16, 178
MAV_FRAME_GLOBAL, MAV_FRAME_MISSION, MAV_FRAME_GLOBAL_RELATIVE_ALT = 0, 2, 3
MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_TYPE_SURFACE_BOAT = 3, 11
SPEED_STEP = 0.2  # a leg whose planned speed differs by more than this share gets its own
SPEED_FLOOR = 0.05  # m/s: ... and by more than this; the least speed ever commanded


def speed_commands(speeds: NDArray[np.float64], points: NDArray[np.float64]
                   ) -> dict[int, float]:
    """The speed to command before each leg where the plan's speed changes: ``{k: m/s}``
    for the leg into waypoint ``k`` (k >= 1; always the first leg), a new command where the
    leg's planned speed differs from the last one commanded by more than
    :data:`SPEED_STEP` of it and :data:`SPEED_FLOOR`. The autopilot then keeps the plan's
    timing leg by leg, as it matters among other vessels."""
    out: dict[int, float] = {}
    last = None
    for k in range(1, len(speeds)):
        v = max(float(speeds[k]), SPEED_FLOOR)
        if last is None or abs(v - last) > max(SPEED_STEP * last, SPEED_FLOOR):
            out[k] = round(v, 3)
            last = out[k]
    return out or {1: round(max(cruise_speed(speeds, points), SPEED_FLOOR), 3)}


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
    changes = speed_commands(speeds, points)
    for k in range(1, len(points)):
        if k in changes:
            lines.append(item(len(lines) - 1, 0, MAV_FRAME_MISSION, MAV_CMD_DO_CHANGE_SPEED,
                              (1.0, changes[k], -1.0, 0.0), 0.0, 0.0))
        hold = hold_s if k == len(points) - 1 else 0.0
        lines.append(item(len(lines) - 1, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                          MAV_CMD_NAV_WAYPOINT, (float(hold), ACCEPTANCE_RADIUS, 0.0, 0.0),
                          lat[k], lon[k]))
    return "\n".join(lines) + "\n"


def qgc(run: RunFiles, hold_s: float = 0.0) -> str:
    """QGroundControl's plan file (docs.qgroundcontrol.com, "Plan File Format")."""
    points, speeds = run.mission
    lat, lon = run.geographic(points[:, 0], points[:, 1])

    def simple(jump: int, command: int, frame: int,
               params: list[float | None]) -> dict[str, object]:
        return {"AMSLAltAboveTerrain": None, "Altitude": 0, "AltitudeMode": 1,
                "autoContinue": True, "command": command, "doJumpId": jump, "frame": frame,
                "params": params, "type": "SimpleItem"}

    items: list[dict[str, object]] = []
    changes = speed_commands(speeds, points)
    for k in range(1, len(points)):
        if k in changes:
            items.append(simple(len(items) + 1, MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_MISSION,
                                [1, changes[k], -1, 0, 0, 0, 0]))
        hold = hold_s if k == len(points) - 1 else 0
        items.append(simple(len(items) + 1, MAV_CMD_NAV_WAYPOINT,
                            MAV_FRAME_GLOBAL_RELATIVE_ALT,
                            [hold, ACCEPTANCE_RADIUS, 0, None, round(float(lat[k]), 9),
                             round(float(lon[k]), 9), 0]))

    def ring(xy: NDArray[np.float64]) -> list[list[float]]:
        la, lo = run.geographic(xy[:, 0], xy[:, 1])
        return [[round(float(a), 9), round(float(b), 9)] for a, b in zip(la, lo, strict=True)]

    polygons = [{"inclusion": True, "polygon": ring(area_ring(run.summary["area"])),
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
            polygons.append({"inclusion": False, "polygon": ring(obstacle_rings(o)[0]),
                             "version": 1})
    plan = {"fileType": "Plan", "groundStation": "asvtraj", "version": 1,
            "mission": {"cruiseSpeed": round(cruise_speed(speeds, points), 3), "firmwareType":
                        MAV_AUTOPILOT_ARDUPILOTMEGA, "globalPlanAltitudeMode": 1,
                        "hoverSpeed": round(cruise_speed(speeds, points), 3), "items": items,
                        "plannedHomePosition": [round(float(lat[0]), 9),
                                                round(float(lon[0]), 9), 0],
                        "vehicleType": MAV_TYPE_SURFACE_BOAT, "version": 2},
            "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
            "rallyPoints": {"points": [], "version": 2}}
    return json.dumps(plan, indent=2) + "\n"

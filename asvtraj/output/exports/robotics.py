"""Robotics middleware in local metres: a ROS 2 ``nav_msgs/msg/Path`` (``path.yaml``, frame
``map``, REP 103's ENU) and a MOOS-IvP ``BHV_Waypoint`` block (``moos.bhv``).
"""

from __future__ import annotations

import calendar
import math

from asvtraj.output.exports.missions import ACCEPTANCE_RADIUS, cruise_speed
from asvtraj.output.exports.runs import RunFiles, departure_time


def ros2(run: RunFiles, frame_id: str = "map", departure: str | None = None) -> str:
    """A ``nav_msgs/msg/Path`` as YAML (the form ``ros2 topic pub`` and ``ros2 bag`` take):
    header, then one stamped pose per knot, the heading as a quaternion about z. Stamps are
    UTC (seconds since 1970, ROS time) from ``departure``; without one, seconds since the
    start."""
    t, x = run.knots

    def stamp(seconds: float) -> str:
        if departure is not None:  # in whole nanoseconds: 1.6e9 s leaves a float 0.2 us
            sec, nanosec = divmod(base_ns + round(seconds * 1e9), 1_000_000_000)
            return f"{{sec: {sec}, nanosec: {nanosec}}}"
        sec = math.floor(seconds)
        return f"{{sec: {sec}, nanosec: {round((seconds - sec) * 1e9) % 1_000_000_000}}}"

    if departure is not None:
        when = departure_time(departure)
        base_ns = (calendar.timegm(when.utctimetuple()) * 1_000_000_000
                   + when.microsecond * 1000)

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
        f"  speed          = {cruise_speed(speeds, points):.2f}",
        f"  capture_radius = {ACCEPTANCE_RADIUS:g}",
        f"  slip_radius    = {4 * ACCEPTANCE_RADIUS:g}",
        f"  points         = {pts}", "  repeat         = 0", "}"]) + "\n"

"""What every export reads from a run folder (:class:`RunFiles`: the summary, the trajectory,
the local frame) and what several formats share.

**Mission waypoints** come from the trajectory, not from the front-end's few waypoints: the
fewest whose straight legs keep within a tolerance of the planned path
(:mod:`~asvtraj.output.exports.missions`), each with the speed that sails its leg in the
plan's time.

``--dt`` also writes ``trajectory_resampled.csv``: the trajectory at a fixed time step, by
the trapezoidal scheme's own interpolation (quadratic states, linear thrusts).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.trajectory import SegmentTrajectory, Trajectory
from asvtraj.errors import UsageError
from asvtraj.output.exports.missions import ALONG_LENGTHS, mission_tolerance, mission_waypoints
from asvtraj.output.run_files import CSV_HEADER
from asvtraj.scenario.geo import LocalFrame

CIRCLE_SIDES = 36  # a cylinder as a polygon where a format has no circle
DEFAULT_DEPARTURE = "1970-01-01T00:00:00Z"  # GPX times count from here without a departure


class ExportError(UsageError):
    """An export that cannot be written as asked (no origin, no trajectory, bad format)."""


@dataclass(frozen=True)
class RunFiles:
    """What a successful run folder holds, read back from its files."""

    folder: Path
    summary: dict[str, Any]  # summary.json as read
    trajectory: Trajectory
    frame: LocalFrame | None
    mission_tolerance: float | None = None  # m, the mission's legs off the path; None: default

    @property
    def name(self) -> str:
        return f"{self.summary['scenario']}_{self.summary['objective']}"

    @property
    def departure(self) -> str | None:
        """The scenario's ``departure`` (UTC, ISO 8601: when t = 0 is), None without one."""
        return self.summary.get("departure")

    @property
    def tolerance(self) -> float:
        """How far (m) the mission's legs may stray from the planned path: as asked, else
        :func:`~asvtraj.output.exports.missions.mission_tolerance` of the run."""
        if self.mission_tolerance is not None:
            return self.mission_tolerance
        return mission_tolerance(self.summary)

    @staticmethod
    def read(folder: Path, mission_tolerance: float | None = None) -> RunFiles:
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
        return RunFiles(folder, summary, trajectory, frame, mission_tolerance)

    @cached_property
    def mission(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:func:`~asvtraj.output.exports.missions.mission_waypoints` of the trajectory
        (within :attr:`tolerance`, timed to one hull length), shared by every format."""
        return mission_waypoints(self.trajectory, self.tolerance,
                                 ALONG_LENGTHS * self.summary["vessel"]["length"])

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


def departure_time(text: str) -> datetime:
    """``text`` (ISO 8601; UTC when it names no zone) as a UTC datetime."""
    try:
        when = datetime.fromisoformat(str(text).strip().replace("Z", "+00:00"))
    except ValueError:
        raise ExportError(f"departure {text!r} is not an ISO 8601 time; write e.g. "
                          "2026-06-01T08:00:00Z") from None
    return when.astimezone(UTC) if when.tzinfo else when.replace(tzinfo=UTC)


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


def obstacle_rings(obstacle: dict[str, Any]) -> list[NDArray[np.float64]]:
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


def area_ring(area: dict[str, Any]) -> NDArray[np.float64]:
    x0, x1, y0, y1 = area["x_min"], area["x_max"], area["y_min"], area["y_max"]
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def _unique_knots(trajectory: Trajectory) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Knot times and states, each junction once."""
    _, t, x, _, _, _ = trajectory.knots()
    keep = np.concatenate([[True], np.diff(t) > 1e-12])
    return t[keep], x[keep]


def resampled_rows(trajectory: Trajectory, dt: float) -> list[list[float]]:
    """``trajectory.csv``'s rows at times 0, dt, 2 dt, ... and the end."""
    t = np.arange(trajectory.t_start, trajectory.t_end, dt)
    t = np.append(t, trajectory.t_end) if trajectory.t_end - t[-1] > 1e-9 else t
    return sampled_rows(trajectory, t)


def sampled_rows(trajectory: Trajectory, t: NDArray[np.float64]) -> list[list[float]]:
    """``trajectory.csv``'s rows at times ``t`` (s, in order, within the trajectory): states
    by the scheme's quadratic interpolation, thrusts and accelerations linear between knots;
    a junction's time belongs to the segment that ends there."""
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

"""What the back-end is asked (rockit's ``Stage``: the problem, apart from its transcription).

A :class:`RouteProblem` is plain data: where the boat starts and must end, the front-end's
segments (each one corridor box, :class:`~asvtraj.frontend.SegmentPlan`), the limits, the
vessel, the model, the objective and its time weight. How it becomes an NLP is
:mod:`asvtraj.transcription`; how that is solved, :mod:`asvtraj.solve`; in which order and
with which fallbacks, :mod:`asvtraj.backend`.

Objectives (the paper's Sec. IV-A), each integrated by the trapezoid rule:

    min_control:      integral (tau_u^2 + tau_r^2) dt + lambda_1 t_i^3 / 3 per segment
    min_acceleration: integral (u_dot^2 + v_dot^2 + r_dot^2) dt + lambda_2 t_i^3 / 3

(integral_0^t lambda s^2 ds = lambda t^3 / 3).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.frontend import SegmentPlan, given_segments
from asvtraj.geometry import Box
from asvtraj.scenario import Limits, Pose
from asvtraj.vessel import Vessel

DEFAULT_INTERVALS = 40
# Time weights lambda, fitted so that paper_fixed.yaml (sequential, fossen) takes the paper's
# total times: 49.21 s (min_control) and 48.12 s (min_acceleration). Recompute with
# `python -m asvtraj.calibration`; see asvtraj/calibration.py.
DEFAULT_TIME_WEIGHT = {"min_control": 0.791188, "min_acceleration": 3.35627e-05}

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RouteProblem:
    """Sail from ``start`` (at rest) through ``segments`` in order to ``goal`` (at rest)."""

    start: Pose
    goal: Pose
    segments: tuple[SegmentPlan, ...]
    area: Box
    limits: Limits
    vessel: Vessel
    model: str = "fossen"
    objective: str = "min_control"
    time_weight: float | None = None
    intervals: int = DEFAULT_INTERVALS

    @staticmethod
    def through(points: ArrayLike, corridors: Sequence[Box], *, area: Box,
                start_heading: float, goal_heading: float, limits: Limits, vessel: Vessel,
                **options: object) -> RouteProblem:
        """The problem of sailing the polyline ``points`` ((S + 1, 2)), one corridor per leg,
        every point fixed (the paper's waypoints)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return RouteProblem(start=Pose(float(p[0, 0]), float(p[0, 1]), start_heading),
                            goal=Pose(float(p[-1, 0]), float(p[-1, 1]), goal_heading),
                            segments=given_segments(p, tuple(corridors)), area=area,
                            limits=limits, vessel=vessel, **options)

    @property
    def count(self) -> int:
        """The number of segments."""
        return len(self.segments)

    @property
    def points(self) -> Array:
        """(S + 1, 2): the start, then where each segment ends on the route."""
        return np.vstack([self.start.xy, *[s.end for s in self.segments]])

    @property
    def corridors(self) -> tuple[Box, ...]:
        return tuple(s.corridor for s in self.segments)

    @property
    def weight(self) -> float:
        return DEFAULT_TIME_WEIGHT[self.objective] if self.time_weight is None \
            else self.time_weight

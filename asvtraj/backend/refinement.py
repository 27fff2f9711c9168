"""Local mesh refinement: one segment of an answer solved again on finer intervals, between
the answer's own states and thrusts at its two ends and in its own time (what
:func:`asvtraj.backend.strategies.refine` does on long routes, where solving the whole route
again costs seconds).

Pinning both ends and the time keeps everything else as it was: the other segments, the
junctions (states, thrusts and so accelerations stay continuous) and, among traffic, when the
boat passes every other vessel. The price is optimality across the junctions, which the
whole-route solve would trade; a segment that strayed far may find no room at all, and the
caller then solves the whole route.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from asvtraj.backend.problem import RouteProblem
from asvtraj.backend.solve import IpoptSettings, SegmentSolution, solve
from asvtraj.backend.trajectory import Trajectory
from asvtraj.backend.transcription import segment_trajectories
from asvtraj.backend.windows import nlp_bounds, nlp_for, window_for


@dataclass(frozen=True)
class Resolved:
    """The trajectory with its segments solved again, the solves, the NLP builds' time, and
    how much the objective changed: each segment's on its new grid against the old segment's
    resampled onto it."""

    trajectory: Trajectory
    solves: tuple[SegmentSolution, ...]
    build_s: float
    cost_change: float


def resolve_segments(problem: RouteProblem, trajectory: Trajectory, segments: Sequence[int],
                     settings: IpoptSettings) -> Resolved:
    """``trajectory`` with each of ``segments`` solved again on its own, on the intervals
    ``problem`` now gives it (see the module docstring). Raises
    :class:`~asvtraj.backend.solve.SolveFailed` when one does not solve."""
    if problem.traffic and problem.schedule is not None:
        settings = settings.warm()  # the old segment is a nearly feasible guess
    segs = list(trajectory.segments)
    solves, build_s, change = [], 0.0, 0.0
    for s in segments:
        old = segs[s]
        duration = float(old.t[-1] - old.t[0])
        nlp, built = nlp_for(problem, s, 1, settings)
        window = replace(window_for(problem, s, 1, (old.x[0], old.F[0], float(old.t[0])),
                                    float(old.x[-1, 2])),
                         ends=(old.x[-1, :2].copy(),), goal_velocity=tuple(old.x[-1, 3:]),
                         goal_thrust=tuple(old.F[-1]), durations=(duration,))
        guess = Trajectory((old,)).resampled([problem.intervals_of(s)]).segments[0]
        z0 = nlp.pack(guess.x, guess.F, np.array([duration]))
        bounds = nlp_bounds(problem, window)
        z, info = solve(nlp, bounds, [z0], s + 1, settings)
        before = float(nlp.functions(z0, nlp.parameters(window, bounds.weights))[0])
        change += info.cost - before * bounds.weights.scale
        segs[s] = segment_trajectories(nlp, z, float(old.t[0]), problem.environment)[0]
        solves.append(info)
        build_s += built
    return Resolved(Trajectory(tuple(segs)), tuple(solves), build_s, change)

"""The COLREGs in the back-end: where the knots of a window are guessed to be (the
front-end's schedule), which :func:`asvtraj.traffic.sides.rule_rows` turns into the
half-planes of the side each vessel is passed on (each rule's own rows,
:mod:`asvtraj.traffic.rulebook`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from asvtraj.geometry.shapes import arc_lengths

if TYPE_CHECKING:
    from asvtraj.backend.problem import RouteProblem

Array = NDArray[np.float64]


def window_knots(problem: RouteProblem, first: int, take: int, clock: tuple[Array, Array],
                 ends: Array) -> tuple[Array, Array]:
    """The guessed time and position of every knot of the window over segments ``first`` ..
    ``first + take - 1``: spread evenly in arc length within each segment (as the route
    guess spreads them), timed by ``clock`` (arc lengths, times)."""
    cum_path = arc_lengths(problem.path)
    arcs: list[Array] = []
    for s in range(first, first + take):
        begin = ends[s - 1] if s > 0 else 0.0
        n = problem.intervals_of(s)
        arcs.append(np.linspace(begin, ends[s], n + 1)[(1 if arcs else 0):])
    arc = np.concatenate(arcs)
    times = np.interp(arc, *clock)
    path = problem.path
    points = np.column_stack([np.interp(arc, cum_path, path[:, 0]),
                              np.interp(arc, cum_path, path[:, 1])])
    return times, points

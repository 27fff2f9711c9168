"""From an RRT* path to the route: the taut polyline of its homotopy.

Terms: the *route* is the polyline start -> vertices -> goal; a *leg* is one of its straight
pieces. The route's vertices are not points the boat must pass: the back-end holds it to the
corridors grown around the route (:mod:`asvtraj.frontend.corridors`), and the route is their
skeleton.

The steps (OMPL keeps the same kind in ``PathSimplifier``, apart from its planners):

1. **Shortcut.** From each kept vertex, jump to the farthest later vertex of the RRT* path that
   it can reach in one free move; repeat from there. The RRT* tree's detours go; the turning
   points stay.
2. **Tighten.** Pattern search on every interior vertex: try moves in eight directions, keep a
   move when both legs it touches stay free and the route gets shorter, halve the step when
   nothing helps, stop at ``tol``. Every few rounds a vertex is dropped if the leg that
   replaces it is free. This pulls the route taut against the obstacles, each vertex resting
   against one, without leaving its homotopy class (every move is small and checked).
3. **Refine.** Round an obstacle the taut string is an arc; a polyline with one vertex there
   is longer by 2 R tan(a / 2) - R a (a the arc's angle; 0.36 m for a right angle at
   R = 0.9 m). So each vertex is *chamfered* (replaced by two points along its legs, pulled
   taut again, locally), then every leg is split at its middle and the whole route
   tightened again, each while that shortens the route by more than :data:`REFINE_GAIN`;
   doubling the vertices round an arc quarters its excess.

Every move the route keeps is checked through the ``FreeSpace`` the planner used (a disc swept
along each leg, :class:`asvtraj.world.space.DiscSpace`), so the route keeps its guarantee.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.frontend.rrtstar import FreeSpace
from asvtraj.geometry.shapes import polyline_length

Array = NDArray[np.float64]

REFINE_GAIN = 0.005  # m: a chamfer is kept only if it shortens the route by more than this
REFINE_ROUNDS = 4  # chamfer passes at most (each can quarter an arc's excess)

_DIRECTIONS = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]],
                       dtype=float) / np.array([1, 1, 1, 1, math.sqrt(2), math.sqrt(2),
                                                math.sqrt(2), math.sqrt(2)])[:, None]


@dataclass(frozen=True)
class Route:
    """``points`` (K + 2, 2): start, the K interior vertices, goal. ``rrt_length`` is the
    length of the RRT* path it came from."""

    points: NDArray[np.float64]
    rrt_length: float

    @property
    def waypoints(self) -> NDArray[np.float64]:
        """(K, 2) interior vertices only."""
        return self.points[1:-1]

    @property
    def length(self) -> float:
        return polyline_length(self.points)


def min_leg_time(distance: float, speed_max: float, accel_max_force: float, mass: float,
                 damping: float) -> float:
    """Shortest time (s) to sail ``distance`` from rest in a straight line.

    Full thrust F = ``accel_max_force`` against linear drag: u(t) = u_ss (1 - exp(-t / tau)),
    u_ss = F / Xu, tau = m / Xu (Fossen 2011, the surge equation with v = r = 0), capped at
    ``speed_max``. Distance covered: s(t) = u_ss (t - tau (1 - exp(-t / tau))) until the cap.
    """
    if distance <= 0.0:
        return 0.0
    u_ss = accel_max_force / damping
    tau = mass / damping
    cap = min(speed_max, u_ss)
    if cap <= 0.0:
        return math.inf

    def covered(t: float) -> float:
        return u_ss * (t - tau * (1.0 - math.exp(-t / tau)))

    if speed_max < u_ss:
        t_cap = -tau * math.log(1.0 - speed_max / u_ss)
        if covered(t_cap) <= distance:
            return t_cap + (distance - covered(t_cap)) / speed_max
    lo, hi = 0.0, 1.0
    while covered(hi) < distance:
        hi *= 2.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if covered(mid) < distance else (lo, mid)
    return hi


def shortcut(path: ArrayLike, space: FreeSpace) -> NDArray[np.float64]:
    """Step 1: greedy farthest-reachable shortcutting of a polyline ((N, 2) -> (M, 2))."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) <= 2:
        return p.copy()
    kept = [0]
    i = 0
    while i < len(p) - 1:
        j = len(p) - 1
        while j > i + 1 and not space.segment_free(p[i], p[j]):
            j -= 1
        kept.append(j)
        i = j
    return p[kept]


def route_free(points: ArrayLike, space: FreeSpace) -> bool:
    """True when every vertex and every leg of the polyline is free in ``space``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return all(space.is_free(q) for q in p) and all(
        space.segment_free(a, b) for a, b in zip(p[:-1], p[1:], strict=True))


def _legs_free(space: FreeSpace, a: Array, x: Array, b: Array) -> bool:
    return space.is_free(x) and space.segment_free(a, x) and space.segment_free(x, b)


def _drop_vertices(p: list[Array], space: FreeSpace) -> bool:
    """Remove interior vertices whose neighbours see each other. Returns whether anything
    was removed."""
    changed = False
    i = 1
    while i < len(p) - 1:
        if space.segment_free(p[i - 1], p[i + 1]):
            del p[i]
            changed = True
        else:
            i += 1
    return changed


def _pattern_search(p: list[Array], space: FreeSpace, step: float, tol: float,
                    indices: Sequence[int] | None, rounds: int) -> None:
    """Step 2's pattern search on the vertices ``indices`` of ``p`` (all interior ones when
    None, dropping redundant ones every fourth round), in place."""
    h = step
    for round_ in range(rounds):
        improved = False
        for i in (range(1, len(p) - 1) if indices is None else indices):
            a, b = p[i - 1], p[i + 1]
            here = math.dist(p[i], a) + math.dist(b, p[i])
            trial = p[i] + h * _DIRECTIONS
            lengths = np.hypot(*(trial - a).T) + np.hypot(*(b - trial).T)
            for k in np.argsort(lengths):  # the shortest free move, checked in that order
                if lengths[k] >= here - 1e-12:
                    break
                if _legs_free(space, a, trial[k], b):
                    p[i] = trial[k]
                    improved = True
                    break
        if indices is None and round_ % 4 == 3 and _drop_vertices(p, space):
            improved = True
        if not improved:
            if h <= tol:
                break
            h *= 0.5


def tighten(points: ArrayLike, space: FreeSpace, step: float, tol: float = 1e-3,
            rounds: int = 200) -> NDArray[np.float64]:
    """Step 2: pattern search on the interior vertices (see the module docstring)."""
    p = [np.array(q, dtype=float) for q in np.asarray(points, dtype=float).reshape(-1, 2)]
    _pattern_search(p, space, step, tol, None, rounds)
    _drop_vertices(p, space)
    return np.array(p)


def refine(points: ArrayLike, space: FreeSpace, step: float, tol: float = 1e-3,
           gain: float = REFINE_GAIN, rounds: int = REFINE_ROUNDS) -> NDArray[np.float64]:
    """Step 3 (see the module docstring): chamfer the vertices, then split the legs, each
    while that shortens the route by more than ``gain``."""
    p = [np.array(q, dtype=float) for q in np.asarray(points, dtype=float).reshape(-1, 2)]
    for _ in range(rounds):
        accepted = False
        i = 1
        while i < len(p) - 1:
            trial = _chamfer(p, i, space, step, tol)
            if trial is not None and \
                    polyline_length(np.array(p)) - polyline_length(np.array(trial)) > gain:
                p, accepted = trial, True
                i += 2
            else:
                i += 1
        if not accepted:
            break
    route = tighten(np.array(p), space, min(step, 0.1), tol)
    # Vertices that rest against an obstacle cannot be chamfered (the chord would cut into
    # it); a new vertex in the middle of each leg lets the pattern search walk the old ones
    # round the obstacle instead.
    for _ in range(rounds):
        split = [route[0]]
        for a, b in zip(route[:-1], route[1:], strict=True):
            split += [0.5 * (a + b), b]
        tightened = tighten(np.array(split), space, min(step, 0.1), tol)
        if polyline_length(route) - polyline_length(tightened) <= gain:
            break
        route = tightened
    return route


def _chamfer(p: list[Array], i: int, space: FreeSpace, step: float,
             tol: float) -> list[Array] | None:
    """Vertex ``i`` replaced by two points along its legs, as far out as the chord between
    them stays free (at most a third of the shorter leg), then pulled taut: the route, or
    None when no chamfer is free."""
    v, a, b = p[i], p[i - 1], p[i + 1]
    longest = min(math.dist(v, a), math.dist(v, b)) / 3.0
    if longest < tol:
        return None
    ua, ub = (a - v) / math.dist(v, a), (b - v) / math.dist(v, b)

    def free(arm: float) -> bool:
        first, second = v + arm * ua, v + arm * ub
        return space.is_free(first) and space.is_free(second) and \
            space.segment_free(first, second)

    lo, hi = 0.0, longest
    if not free(tol):
        return None
    if free(hi):
        lo = hi
    else:
        lo = tol
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if free(mid) else (lo, mid)
    trial = [*p[:i], v + lo * ua, v + lo * ub, *p[i + 1:]]
    _pattern_search(trial, space, min(step, lo), tol, (i, i + 1), 64)
    return trial


def extract_route(path: ArrayLike, space: FreeSpace, *, tighten_step: float,
                  tighten_tol: float = 1e-3) -> Route:
    """Steps 1-3 on an RRT* path (N, 2), start -> goal."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    rrt_length = polyline_length(p)
    route = shortcut(p, space)
    route = tighten(route, space, tighten_step, tighten_tol)
    route = refine(route, space, tighten_step, tighten_tol)
    return Route(points=route, rrt_length=rrt_length)


def split_evenly(length: float, leg_time: Callable[[float], float], time_max: float) -> int:
    """The fewest equal pieces a stretch of ``length`` (m) must be cut into so that each can
    be sailed from rest within ``time_max`` (``leg_time(distance)`` is the shortest time)."""
    pieces = 1
    while leg_time(length / pieces) > time_max and pieces < 10_000:
        pieces += 1
    return pieces

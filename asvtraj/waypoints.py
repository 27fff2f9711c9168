"""From an RRT* path to the few waypoints the back-end sails through.

Terms: the *route* is the polyline start -> waypoints -> goal; a *leg* is one of its straight
pieces (a back-end *segment* follows one leg).

The rule, applied in this order (OMPL keeps the same steps in ``PathSimplifier``, apart from
its planners):

1. **Shortcut.** From each kept vertex, jump to the farthest later vertex of the RRT* path that
   it can reach in one free move; repeat from there. The RRT* tree's detours go; the turning
   points stay.
2. **Tighten.** Pattern search on every interior vertex: try moves in eight directions, keep a
   move when both legs it touches stay free and the route gets shorter, halve the step when
   nothing helps, stop at ``tighten_tol``. Every few rounds a vertex is dropped if the leg
   that replaces it is free. This pulls the route taut against the obstacles. Then two
   neighbouring waypoints are merged where that lengthens the route by less than
   :data:`WAYPOINT_GAIN`, and corner steps are added where they shorten it by more (up to
   :data:`MAX_WAYPOINTS`), each followed by tightening again.
3. **Drop short legs.** A leg shorter than ``min_leg`` (default: half the hull length) does not
   matter to a boat of that size; one of its ends is removed if the merged leg is free.
4. **Split slow legs.** A leg that the boat cannot sail within ``segment_time_max`` at full
   thrust and the speed limit, accelerating from rest (:func:`min_leg_time`), is cut into the
   fewest equal legs that it can.

Every move the route keeps is checked through the same ``FreeSpace`` the planner used, so the
route keeps whatever guarantee that space gives (with :class:`asvtraj.world.BoxSpace`: every
leg's bounding box is clear, so a sailing corridor can hold it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry import polyline_length
from asvtraj.rrtstar import FreeSpace

# A waypoint must earn its place: one is added only if the route gets this much shorter, and
# two are merged into one if the route gets less than this much longer (m).
WAYPOINT_GAIN = 0.02
MAX_WAYPOINTS = 5  # corner steps are added only up to this many waypoints

_DIRECTIONS = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]],
                       dtype=float) / np.array([1, 1, 1, 1, math.sqrt(2), math.sqrt(2),
                                                math.sqrt(2), math.sqrt(2)])[:, None]


@dataclass(frozen=True)
class Route:
    """``points`` (K + 2, 2): start, the K waypoints, goal. ``rrt_length`` is the input's."""

    points: NDArray[np.float64]
    rrt_length: float
    splits: int = 0  # legs added by step 4

    @property
    def waypoints(self) -> NDArray[np.float64]:
        """(K, 2) interior points only."""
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
    else:
        t_cap = math.inf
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


def _legs_free(space: FreeSpace, a: NDArray, x: NDArray, b: NDArray) -> bool:
    return space.is_free(x) and space.segment_free(a, x) and space.segment_free(x, b)


def _drop_vertices(p: list[NDArray], space: FreeSpace, min_leg: float = 0.0) -> bool:
    """Remove interior vertices whose neighbours see each other; with ``min_leg`` only those
    beside a leg shorter than it. Returns whether anything was removed."""
    changed = False
    i = 1
    while i < len(p) - 1:
        short = min(math.dist(p[i], p[i - 1]), math.dist(p[i + 1], p[i]))
        if (min_leg <= 0.0 or short < min_leg) and space.segment_free(p[i - 1], p[i + 1]):
            del p[i]
            changed = True
        else:
            i += 1
    return changed


def tighten(points: ArrayLike, space: FreeSpace, step: float, tol: float = 1e-3,
            rounds: int = 200) -> NDArray[np.float64]:
    """Step 2: pattern search on the interior vertices (see the module docstring)."""
    p = [np.array(q, dtype=float) for q in np.asarray(points, dtype=float).reshape(-1, 2)]
    h = step
    for round_ in range(rounds):
        improved = False
        for i in range(1, len(p) - 1):
            a, b = p[i - 1], p[i + 1]
            here = math.dist(p[i], a) + math.dist(b, p[i])
            best, best_len = None, here - 1e-12
            trial = p[i] + h * _DIRECTIONS
            lengths = np.hypot(*(trial - a).T) + np.hypot(*(b - trial).T)
            for x, length in zip(trial, lengths, strict=True):
                if length < best_len and _legs_free(space, a, x, b):
                    best, best_len = x, float(length)
            if best is not None:
                p[i] = best
                improved = True
        if round_ % 4 == 3 and _drop_vertices(p, space):
            improved = True
        if not improved:
            if h <= tol:
                break
            h *= 0.5
    _drop_vertices(p, space)
    return np.array(p)


def insert_vertices(points: ArrayLike, space: FreeSpace, step: float, tol: float,
                    gain: float, max_vertices: int) -> NDArray[np.float64]:
    """Step 2b: add a vertex where it shortens the route by more than ``gain``.

    Candidates are each leg split at its midpoint and each interior vertex chamfered (replaced
    by two points a quarter of the way along its legs), each tightened again; the best is kept
    and the search repeats. This lets a route whose legs must keep their bounding boxes clear
    step round an obstacle's corner instead of cutting wide of it.
    """
    best = np.asarray(points, dtype=float).reshape(-1, 2)
    best_len = polyline_length(best)
    while len(best) < max_vertices:
        candidates = [np.insert(best, i + 1, 0.5 * (best[i] + best[i + 1]), axis=0)
                      for i in range(len(best) - 1)]
        for i in range(1, len(best) - 1):
            v, d_in, d_out = best[i], best[i] - best[i - 1], best[i + 1] - best[i]
            # Chamfers: along the legs, and axis-aligned (back along one axis, on along the
            # other), the shape of a box-feasible step round a corner.
            pairs = [(v - 0.25 * d_in, v + 0.25 * d_out)]
            for k in (0, 1):
                back = np.zeros(2)
                back[k] = -0.25 * step * np.sign(d_in[k])
                on = np.zeros(2)
                on[1 - k] = 0.25 * step * np.sign(d_out[1 - k])
                pairs.append((v + back, v + on))
            candidates += [np.vstack([best[:i], a, b, best[i + 1:]]) for a, b in pairs]
        found = None
        for trial in candidates:
            if not route_free(trial, space):
                continue  # a chamfer may cut into an obstacle; a split never does
            trial = tighten(trial, space, step, tol)
            length = polyline_length(trial)
            if len(trial) <= max_vertices and length < best_len - gain:
                found, best_len = trial, length
        if found is None:
            break
        best = found
    return best


def merge_vertices(points: ArrayLike, space: FreeSpace, step: float, tol: float,
                   cost: float) -> NDArray[np.float64]:
    """Step 2c: replace two neighbouring waypoints by one where that costs less than ``cost``
    of route length. Candidates for the one are either point, their midpoint and the two
    corners of their bounding box; each is tightened again. The cheapest merge is kept and
    the search repeats."""
    best = np.asarray(points, dtype=float).reshape(-1, 2)
    while len(best) > 3:
        length = polyline_length(best)
        found, found_len = None, length + cost
        for i in range(1, len(best) - 2):
            a, b = best[i], best[i + 1]
            for v in (a, b, 0.5 * (a + b), np.array([a[0], b[1]]), np.array([b[0], a[1]])):
                trial = np.vstack([best[:i], v, best[i + 2:]])
                if not route_free(trial, space):
                    continue
                trial = tighten(trial, space, step, tol)
                if polyline_length(trial) < found_len:
                    found, found_len = trial, polyline_length(trial)
        if found is None:
            break
        best = found
    return best


def split_slow_legs(points: ArrayLike, leg_time: Callable[[float], float],
                    time_max: float) -> tuple[NDArray[np.float64], int]:
    """Step 4: cut each leg into the fewest equal pieces sailable within ``time_max``. The
    pieces of a free leg are free in either space (their moves, or boxes, lie within it)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    out = [p[0]]
    added = 0
    for a, b in zip(p[:-1], p[1:], strict=True):
        length = float(np.linalg.norm(b - a))
        pieces = 1
        while leg_time(length / pieces) > time_max and pieces < 10_000:
            pieces += 1
        for k in range(1, pieces):
            out.append(a + (b - a) * k / pieces)
        added += pieces - 1
        out.append(b)
    return np.array(out), added


def extract_route(path: ArrayLike, space: FreeSpace, *, tighten_step: float,
                  min_leg: float, leg_time: Callable[[float], float], time_max: float,
                  tighten_tol: float = 1e-3) -> Route:
    """Steps 1-4 on an RRT* path (N, 2), start -> goal."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    rrt_length = polyline_length(p)
    route = shortcut(p, space)
    route = tighten(route, space, tighten_step, tighten_tol)
    route = merge_vertices(route, space, tighten_step, tighten_tol, cost=WAYPOINT_GAIN)
    route = insert_vertices(route, space, tighten_step, tighten_tol, gain=WAYPOINT_GAIN,
                            max_vertices=max(len(route), MAX_WAYPOINTS + 2))
    pts = [np.array(q) for q in route]
    _drop_vertices(pts, space, min_leg=min_leg)
    route, added = split_slow_legs(np.array(pts), leg_time, time_max)
    return Route(points=route, rrt_length=rrt_length, splits=added)

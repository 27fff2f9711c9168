"""The exact shortest path for a disc among the obstacles: the limit RRT* converges to.

For tests and benchmarks only, never for planning. A disc of radius rho moves among obstacles
exactly when its centre moves among the obstacles grown by rho. Shortest paths there are
taut strings: straight segments tangent to the grown obstacles' convex corners, joined by arcs
around those corners (Lozano-Perez & Wesley 1979; the "tangent graph"). A grown rectangle's
corners are discs of radius rho on its corners, a grown cylinder is a disc of radius r + rho,
so every obstacle becomes a set of circles, and the path is a shortest path in the graph of
start, goal and the circles' tangent points, whose edges are the free bitangent segments and
the free arcs between neighbouring tangent points on one circle. Every edge is checked
against the exact distances of :mod:`asvtraj.geometry.obstacles`.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.distance import (
    point_signed_distance,
)
from asvtraj.geometry.obstacles import Obstacle
from asvtraj.geometry.shapes import Box

Array = NDArray[np.float64]

_EPS = 1e-9
_ARC_STEP = 0.02  # m between the points at which an arc's clearance is checked


@dataclass(frozen=True)
class ReferencePath:
    """``length`` (m, inf when no path exists) and the path as an (N, 2) polyline."""

    length: float
    points: NDArray[np.float64]


def _circles(obstacles: Sequence[Obstacle], rho: float) -> list[tuple[Array, float]]:
    return [c for o in obstacles for c in o.circles(rho)]


def _segment_clear(a: Array, b: Array, obstacles: Sequence[Obstacle], rho: float,
                   inner: Box) -> bool:
    if not (inner.contains(a, 1e-7) and inner.contains(b, 1e-7)):
        return False
    return all(o.segment_distance(a, b) >= rho - 1e-7 for o in obstacles)


def _points_clear(points: Array, obstacles: Sequence[Obstacle], rho: float,
                  inner: Box) -> bool:
    if not inner.contains(points, 1e-7):
        return False
    return all(bool(np.all(point_signed_distance(o, points) >= rho - 1e-7)) for o in obstacles)


def _point_tangents(p: Array, c: Array, r: float) -> list[Array]:
    d = float(np.linalg.norm(p - c))
    if d < r - _EPS:
        return []
    if r <= _EPS:
        return [c.copy()]
    base = math.atan2(p[1] - c[1], p[0] - c[0])
    alpha = math.acos(min(1.0, r / d))
    return [c + r * np.array([math.cos(base + s * alpha), math.sin(base + s * alpha)])
            for s in (-1.0, 1.0)]


def _bitangents(c1: Array, r1: float, c2: Array, r2: float) -> list[tuple[Array, Array]]:
    """The (up to four) common tangent segments of two circles, as (point on 1, point on 2)."""
    d = float(np.linalg.norm(c2 - c1))
    if d < _EPS:
        return []
    v = (c2 - c1) / d
    out = []
    for r2s in (r2, -r2):  # same side (outer tangents), opposite sides (inner tangents)
        c = (r1 - r2s) / d
        if c * c > 1.0:
            continue
        h = math.sqrt(max(0.0, 1.0 - c * c))
        for k in (1.0, -1.0):
            n = np.array([v[0] * c - k * h * v[1], v[1] * c + k * h * v[0]])
            out.append((c1 + r1 * n, c2 + r2s * n))
    return out


def shortest_path(obstacles: Sequence[Obstacle], area: Box, start: ArrayLike, goal: ArrayLike,
                  radius: float) -> ReferencePath:
    """Exact shortest collision-free path of a disc of ``radius`` from start to goal."""
    s = np.asarray(start, dtype=float)[:2]
    g = np.asarray(goal, dtype=float)[:2]
    inner = area.shrunk(radius)
    circles = _circles(obstacles, radius)
    # Nodes: 0 = start, 1 = goal, then tangent points, each remembered with its circle.
    nodes: list[Array] = [s, g]
    on_circle: list[int] = [-1, -1]
    edges: dict[int, list[tuple[int, float]]] = {}

    def node(point: Array, circle: int) -> int:
        nodes.append(point)
        on_circle.append(circle)
        return len(nodes) - 1

    def connect(i: int, j: int, length: float) -> None:
        edges.setdefault(i, []).append((j, length))
        edges.setdefault(j, []).append((i, length))

    def try_segment(i: int, j: int) -> None:
        if _segment_clear(nodes[i], nodes[j], obstacles, radius, inner):
            connect(i, j, float(np.linalg.norm(nodes[i] - nodes[j])))

    if not (_points_clear(np.vstack([s, g]), obstacles, radius, inner)):
        return ReferencePath(math.inf, np.empty((0, 2)))
    try_segment(0, 1)
    for ci, (c, r) in enumerate(circles):
        for end in (0, 1):
            for t in _point_tangents(nodes[end], c, r):
                try_segment(end, node(t, ci))
    for ci in range(len(circles)):
        for cj in range(ci + 1, len(circles)):
            (c1, r1), (c2, r2) = circles[ci], circles[cj]
            for p1, p2 in _bitangents(c1, r1, c2, r2):
                if _segment_clear(p1, p2, obstacles, radius, inner):
                    connect(node(p1, ci), node(p2, cj), float(np.linalg.norm(p2 - p1)))
    # Arcs between neighbouring tangent points on each circle.
    arcs: dict[tuple[int, int], tuple[Array, float, float]] = {}
    for ci, (c, r) in enumerate(circles):
        members = [k for k, owner in enumerate(on_circle) if owner == ci]
        if r <= _EPS or len(members) < 2:
            for a in members:  # a point-circle: its tangent points coincide
                for b in members:
                    if a < b:
                        connect(a, b, 0.0)
            continue
        angles = sorted((math.atan2(nodes[k][1] - c[1], nodes[k][0] - c[0]), k) for k in members)
        for (a0, ka), (a1, kb) in zip(angles, angles[1:] + [(angles[0][0] + 2 * math.pi,
                                                              angles[0][1])], strict=True):
            sweep = a1 - a0
            if sweep < _EPS:
                connect(ka, kb, 0.0)
                continue
            count = max(2, int(math.ceil(r * sweep / _ARC_STEP)) + 1)
            theta = np.linspace(a0, a1, count)
            pts = c + r * np.stack([np.cos(theta), np.sin(theta)], axis=1)
            if _points_clear(pts, obstacles, radius, inner):
                connect(ka, kb, r * sweep)
                arcs[(ka, kb)] = (c, r, a0)
                arcs[(kb, ka)] = (c, r, a0)
    # Dijkstra from the start.
    dist = {0: 0.0}
    prev: dict[int, int] = {}
    queue = [(0.0, 0)]
    done: set[int] = set()
    while queue:
        d, i = heapq.heappop(queue)
        if i in done:
            continue
        done.add(i)
        if i == 1:
            break
        for j, w in edges.get(i, []):
            nd = d + w
            if nd < dist.get(j, math.inf) - 1e-15:
                dist[j] = nd
                prev[j] = i
                heapq.heappush(queue, (nd, j))
    if 1 not in dist:
        return ReferencePath(math.inf, np.empty((0, 2)))
    chain = [1]
    while chain[-1] != 0:
        chain.append(prev[chain[-1]])
    chain.reverse()
    points = [nodes[chain[0]]]
    for a, b in zip(chain, chain[1:], strict=False):
        if (a, b) in arcs:
            c, r, _ = arcs[(a, b)]
            t0 = math.atan2(nodes[a][1] - c[1], nodes[a][0] - c[0])
            t1 = math.atan2(nodes[b][1] - c[1], nodes[b][0] - c[0])
            sweep = (t1 - t0 + math.pi) % (2 * math.pi) - math.pi
            theta = np.linspace(t0, t0 + sweep, max(2, int(abs(sweep) * r / _ARC_STEP) + 2))
            points.extend(c + r * np.stack([np.cos(theta[1:]), np.sin(theta[1:])], axis=1))
        else:
            points.append(nodes[b])
    return ReferencePath(float(dist[1]), np.array(points))

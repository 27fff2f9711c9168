"""Sailing corridors (the paper's Sec. IV-B): axis-aligned boxes the vessel's centre must
stay in, one per segment, so the optimised trajectory cannot cut a corner into an obstacle.

A corridor is grown from the bounding box of a stretch of route, side by side in small steps
(round-robin, so no side runs away with the space), until each side meets an obstacle grown by
the :func:`~asvtraj.world.space.safety_radius` or the area shrunk by the
:func:`~asvtraj.world.space.edge_radius`; a final bisection brings each blocked side to within
``tol`` of contact (:func:`grow`). Because the obstacles are grown by the hull's circumscribed
radius, any centre position inside the box keeps the whole hull clear at any heading.

Where one box cannot hold the route (a diagonal leg past a corner: its bounding box holds the
corner), the route is covered by a *chain* of boxes (:func:`corridor_chain`): from where the
route enters a box, the longest stretch whose bounding box is clear is grown into the box;
the route then runs on inside the grown box until it leaves it, and the next box starts a
little before that, so consecutive boxes overlap on the route. The trajectory may cross from
one box to the next anywhere in their overlap. The route is never bent to fit a box.

Corridors given in the scenario are used as they are, as bounds on the centre point, as the
paper does.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.shapes import Box, PointLike, arc_lengths, segment_box
from asvtraj.world.collision import World

_SIDES = ("x_max", "y_max", "x_min", "y_min")


def _moved(box: Box, side: str, amount: float) -> Box:
    grow = {"x_max": (0, amount, 0, 0), "y_max": (0, 0, 0, amount),
            "x_min": (-amount, 0, 0, 0), "y_min": (0, 0, -amount, 0)}[side]
    return Box(box.x_min + grow[0], box.x_max + grow[1], box.y_min + grow[2],
               box.y_max + grow[3])


def _room(box: Box, side: str, limits: Box) -> float:
    return {"x_max": limits.x_max - box.x_max, "y_max": limits.y_max - box.y_max,
            "x_min": box.x_min - limits.x_min, "y_min": box.y_min - limits.y_min}[side]


def grow(box: Box, limits: Box, fits: Callable[[Box], bool], step: float | None = None,
         tol: float = 1e-3) -> Box:
    """``box`` grown side by side within ``limits`` while ``fits`` holds (``fits(box)`` must
    hold already): round-robin steps of ``step``, then a bisection of each blocked side to
    within ``tol`` of contact."""
    if step is None:
        step = max(0.01, math.hypot(limits.width, limits.height) / 200.0)
    open_sides = list(_SIDES)
    while open_sides:
        for side in list(open_sides):
            room = _room(box, side, limits)
            move = min(step, room)
            if move > 0.0 and fits(_moved(box, side, move)):
                box = _moved(box, side, move)
                if move < step:
                    open_sides.remove(side)  # reached the limit
                continue
            if move > 0.0:  # blocked within this step: bisect to contact
                lo, hi = 0.0, move
                while hi - lo > tol:
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if fits(_moved(box, side, mid)) else (lo, mid)
                box = _moved(box, side, lo)
            open_sides.remove(side)
    return box


def grow_corridor(a: PointLike, b: PointLike, world: World, radius: float, limits: Box,
                  step: float | None = None, tol: float = 1e-3) -> Box | None:
    """The corridor of the leg ``a``-``b``, or None when even the leg's bounding box is not
    clear (the leg cannot have a corridor)."""
    box = segment_box(a, b)
    if not (limits.contains_box(box, 1e-9) and world.box_free(box, radius)):
        return None
    return grow(box, limits, lambda b: world.box_free(b, radius), step, tol)


def check_corridor(box: Box, a: ArrayLike, b: ArrayLike, world: World, radius: float,
                   limits: Box) -> list[str]:
    """Problems with a grown corridor (empty when it is sound): it must hold its leg, stay
    inside ``limits``, and keep a disc of ``radius`` clear of every obstacle anywhere in it."""
    problems = []
    if not box.contains(np.vstack([np.asarray(a, float), np.asarray(b, float)]), 1e-9):
        problems.append("does not hold its segment")
    if not limits.contains_box(box, 1e-9):
        problems.append("leaves the area")
    hits = world.box_hits(box, radius * (1.0 - 1e-9))
    if hits:
        problems.append(f"meets obstacles {hits} grown by {radius:.3f} m")
    return problems


def corridors_for(points: Sequence[ArrayLike], world: World, radius: float,
                  limits: Box) -> tuple[list[Box | None], list[int]]:
    """One corridor per leg of the route ``points`` (start, waypoints..., goal).

    Returns the corridors and the indices of legs that could not have one (their entries are
    None).
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    boxes: list[Box | None] = []
    failed = []
    for i, (a, b) in enumerate(zip(p[:-1], p[1:], strict=True)):
        box = grow_corridor(a, b, world, radius, limits)
        boxes.append(box)
        if box is None:
            failed.append(i)
    return boxes, failed


OVERLAP_SHARE = 0.1  # the next box of a chain starts this share of a box's stretch before its end
MIN_STRETCH = 1e-4  # m: a box must hold at least this much route, or the chain fails


@dataclass(frozen=True)
class Polyline:
    """A polyline ((N, 2)) read by arc length s in [0, length]."""

    points: NDArray[np.float64]

    @cached_property
    def cumulative(self) -> NDArray[np.float64]:
        return arc_lengths(self.points)

    @property
    def length(self) -> float:
        return float(self.cumulative[-1])

    def at(self, s: float) -> NDArray[np.float64]:
        cum = self.cumulative
        i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2))
        leg = cum[i + 1] - cum[i]
        w = 0.0 if leg <= 0.0 else min(max((s - cum[i]) / leg, 0.0), 1.0)
        point: NDArray[np.float64] = self.points[i] + w * (self.points[i + 1] - self.points[i])
        return point

    def piece(self, s0: float, s1: float) -> NDArray[np.float64]:
        """The stretch from ``s0`` to ``s1`` as a polyline: its ends and the vertices between."""
        cum = self.cumulative
        inner = self.points[(cum > s0) & (cum < s1)]
        return np.vstack([self.at(s0), inner, self.at(s1)])

    def exit(self, s: float, box: Box) -> float:
        """Where (arc length) the polyline, followed from ``s`` (inside ``box``), first leaves
        ``box``; its length if it never does (Liang-Barsky clipping, leg by leg)."""
        cum = self.cumulative
        i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2))
        start = s
        while i < len(cum) - 1:
            a, b = self.at(start), self.points[i + 1]
            d = b - a
            t_out = 1.0
            for p, q in ((-d[0], a[0] - box.x_min), (d[0], box.x_max - a[0]),
                         (-d[1], a[1] - box.y_min), (d[1], box.y_max - a[1])):
                if p > 0.0:
                    t_out = min(t_out, max(q, 0.0) / p)
            if t_out < 1.0:
                leaves: float = start + t_out * (cum[i + 1] - start)
                return leaves
            i += 1
            start = float(cum[i])
        return self.length


@dataclass(frozen=True)
class Link:
    """One box of a corridor chain: the route enters it at arc length ``start`` and leaves it
    at ``end``; the next link starts before ``end``, in the overlap."""

    box: Box
    start: float
    end: float


def corridor_chain(route: ArrayLike, world: World, radius: float, limits: Box,
                   step: float | None = None, tol: float = 1e-3) -> list[Link] | None:
    """The boxes that cover ``route`` ((N, 2)) in order, each grown by :func:`grow` and clear
    of the obstacles grown by ``radius``, consecutive ones overlapping on the route (see the
    module docstring); None when some stretch of the route has no clear box at all."""
    line = Polyline(np.asarray(route, dtype=float).reshape(-1, 2))
    total = line.length

    def fits(box: Box) -> bool:
        return limits.contains_box(box, 1e-9) and world.box_free(box, radius)

    links: list[Link] = []
    s = 0.0
    while True:
        reach = total
        if not fits(Box.around(line.piece(s, total))):
            lo, hi = s, total  # the longest stretch from s whose bounding box is clear
            while hi - lo > 0.1 * MIN_STRETCH:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if fits(Box.around(line.piece(s, mid))) else (lo, mid)
            reach = lo
        if reach - s < MIN_STRETCH and reach < total:
            return None
        box = grow(Box.around(line.piece(s, reach)), limits, fits, step, tol)
        end = max(reach, line.exit(s, box))
        links.append(Link(box, s, end))
        if end >= total - 1e-12:
            return links
        s = end - OVERLAP_SHARE * (end - s)


def check_chain(links: Sequence[Link], route: ArrayLike, world: World, radius: float,
                limits: Box) -> list[str]:
    """Problems with a chain (empty when it is sound): it must start and end with the route,
    each box hold its stretch and meet the next on the route, and every box pass
    :func:`check_corridor`."""
    line = Polyline(np.asarray(route, dtype=float).reshape(-1, 2))
    problems = []
    if not links or links[0].start > 1e-9 or links[-1].end < line.length - 1e-9:
        problems.append("does not cover the whole route")
    for i, link in enumerate(links):
        piece = line.piece(link.start, link.end)
        for p in check_corridor(link.box, piece[0], piece[-1], world, radius, limits):
            problems.append(f"box {i}: {p}")
        if not link.box.contains(piece, 1e-9):
            problems.append(f"box {i}: does not hold its stretch of route")
        if i + 1 < len(links) and links[i + 1].start > link.end + 1e-12:
            problems.append(f"boxes {i} and {i + 1} do not overlap on the route")
    return problems

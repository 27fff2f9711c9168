"""Sailing corridors (the paper's Sec. IV-B): one axis-aligned box per segment that the
vessel's centre must stay in, so the optimised trajectory cannot cut a corner into an obstacle.

A corridor is grown from its leg's bounding box, side by side in small steps (round-robin,
so no side runs away with the space), until each side meets an obstacle grown by the
:func:`~asvtraj.world.safety_radius` or the area shrunk by the
:func:`~asvtraj.world.edge_radius`; a final bisection brings each blocked side to within
``tol`` of contact. Because the obstacles are grown by the hull's circumscribed radius, any
centre position inside the box keeps the whole hull clear at any heading.

Corridors given in the scenario are used as they are, as bounds on the centre point, as the
paper does.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from asvtraj.geometry import Box, segment_box
from asvtraj.world import World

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


def grow_corridor(a: ArrayLike, b: ArrayLike, world: World, radius: float, limits: Box,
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

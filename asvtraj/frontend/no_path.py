"""Why the RRT* found no path, in words a user can act on: whether any path exists for the
planner's disc (and, if not, which obstacles close the goal off), the search's budget and how
it ended, how near its tree came to the goal, and the gaps the disc cannot pass.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from asvtraj.frontend.rrtstar import RrtResult
from asvtraj.world.collision import World
from asvtraj.world.space import DiscSpace, enclosure

Array = NDArray[np.float64]


STOPPED = {  # RrtResult.stopped, in words
    "cap": "stopped at its cap of {cap:,} iterations",
    "iterations": "ran the {iterations:,} iterations asked for",
    "time budget": "stopped at its time budget after {iterations:,} iterations",
    "settled": "stopped when its cost settled, after {iterations:,} iterations",
}


def _search_words(rrt: RrtResult, goal: Array, seed: int) -> str:
    """How the search ran and ended, and how near its tree came to the goal."""
    nearest = float(np.min(np.linalg.norm(rrt.nodes - goal, axis=1))) if len(rrt.nodes) \
        else math.inf
    return (f"{_how(rrt, seed)}; its tree of {len(rrt.nodes):,} nodes came within "
            f"{nearest:.2f} m of the goal")


def _how(rrt: RrtResult, seed: int) -> str:
    how = STOPPED.get(rrt.stopped, "stopped ({stopped})").format(
        cap=rrt.cap, iterations=rrt.iterations, stopped=rrt.stopped)
    return f"RRT* (seed {seed}) {how} in {rrt.elapsed_s:.1f} s"


def channel_fallback(rrt: RrtResult, channel: Array, goal: Array, seed: int) -> str:
    """Why the route is the free water's ``channel`` ((K, 2)), not the RRT*'s path
    (``frontend.fallback`` in summary.json)."""
    length = float(np.hypot(*np.diff(channel, axis=0).T).sum())
    through = f"the channel through the free water ({length:.1f} m, asvtraj.frontend.water)"
    if rrt.status.ok:
        return (f"{_how(rrt, seed)} with a path of {rrt.cost:.1f} m; {through} is shorter, "
                "and the route follows it, pulled taut")
    return (f"{_search_words(rrt, goal, seed)} but did not reach it; the route follows "
            f"{through}, pulled taut")


def no_path_reason(rrt: RrtResult, space: DiscSpace, world: World, start: Array,
                    goal: Array, seed: int) -> str:
    """What the search measured when it found no path: whether any path exists for the
    planner's disc (and, if not, which obstacles close the goal off), the search's budget and
    how it ended, how near its tree came to the goal, and the gaps the disc cannot pass."""
    needed = 2.0 * space.radius
    walled = enclosure(space, start, goal)
    search = f"{_search_words(rrt, goal, seed)}. "
    gaps = world.gaps(needed, space.radius + space.edge_distance)
    if walled is not None:
        inside = [g for g in gaps if g[1] in walled.obstacles and
                  (g[2] in walled.obstacles or (g[2] < 0 and walled.edge))]
        narrow = ""
        if inside:
            width, i, j, where = inside[-1]
            other = "the area's edge" if j < 0 else f"obstacles[{j}]"
            narrow = (f"The widest gap in that wall, {width:.2f} m between obstacles[{i}] and "
                      f"{other} near ({where[0]:.1f}, {where[1]:.1f}), is narrower than the "
                      "disc: a hull could pass it only held along it, which the planner does "
                      "not. ")
        return (f"{walled.describe()} for the planner's disc ({space.radius:.2f} m from "
                f"obstacles, {space.edge_distance:.2f} m from the area's edge, so the hull may "
                f"turn anywhere): no path exists, however long the search. {narrow}{search}Open a "
                f"gap of at least {needed:.2f} m in that wall, or move the goal.")
    reason = f"A path exists for the planner's disc, but {search}"
    if gaps:
        width, i, j, where = gaps[-1]  # the widest of those the disc cannot pass
        between = f"obstacles[{i}] and " + ("the area's edge" if j < 0 else f"obstacles[{j}]")
        reason += (f"{len(gaps)} gap{'s' if len(gaps) > 1 else ''} in the map "
                   f"{'are' if len(gaps) > 1 else 'is'} too narrow for the planner's disc "
                   f"({needed:.2f} m between obstacles), the widest {width:.2f} m between "
                   f"{between} near ({where[0]:.1f}, {where[1]:.1f}). ")
    return reason + "Raise planner.iterations or planner.time_budget_s."

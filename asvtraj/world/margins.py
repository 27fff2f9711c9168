"""The margin: clearance the plan keeps beyond the hull, so that a boat that cannot follow it
to the centimetre still clears what the planner cleared.

The planner keeps the hull's circumscribed disc off every obstacle (:mod:`asvtraj.world.collision`),
which leaves the hull itself centimetres to spare at the closest point. A real boat does not
follow a plan that closely: in the Monte-Carlo trials of :mod:`asvtraj.simulate.trials` (a current
of up to 0.2 m/s that the planner does not know, gusts, +-10 % mass, +-20 % damping, a few
centimetres of start error), the tracking controller stays within 0.26 m (minimum control)
and 0.37 m (minimum acceleration) of the paper map's plans in 95 % of the runs, within 0.29
and 0.23 m on the marina's and 0.24 and 0.27 m on the harbour's (``bench/safety.py``,
``results/bench/safety.md``). Hence :data:`DEFAULT_MARGIN`: sized for a design current of
0.2 m/s that nobody told the planner about.

The margin is a *wish*, kept where the water allows: every obstacle is grown by its own
margin, and the area's four edges moved in by theirs, before the front-end runs (berths,
RRT*, corridors: all see the grown world; the verification sees the real one). A margin is
reduced where keeping it would close or crowd a passage that is open today:

* a gap of width g between two obstacles (or an obstacle and an edge) that the planner's disc
  passes needs ``need`` (the disc's diameter, or its radius plus the half beam at an edge);
  each side keeps at most a quarter of the spare room ``g - need``, so the passage keeps at
  least half of it for steering;
* an obstacle or edge nearer the start or the goal than the planner's disc plus the margin
  gives way to it, so an end the planner could start from today still is one.

The least margin kept, and where, goes into ``summary.json`` (``frontend.margin``) and the
one-line summary. With ``planner.margin`` given in the scenario, that margin is kept
everywhere, or the run fails as it would for any clearance it cannot keep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from asvtraj.geometry.distance import obstacles_signed_distance, point_signed_distance
from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Obstacle
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import Pose, Scenario
from asvtraj.world.collision import World
from asvtraj.world.space import edge_radius

DEFAULT_MARGIN = 0.3  # m beyond the hull (see the module docstring)
PASSAGE_SHARE = 0.25  # of a passage's spare room, the most each side's margin takes
_GIVE = 1e-6  # m an end keeps inside what its margins allow
_SIDES = ("x_min", "x_max", "y_min", "y_max")


@dataclass(frozen=True)
class Limit:
    """Why one obstacle's (or edge's) margin is less than wished."""

    margin: float
    because: str
    near: tuple[float, float]


@dataclass(frozen=True)
class Kept:
    """The least clearance beyond the hull a trajectory keeps, up to the wanted margin:
    ``where`` (an obstacle or an edge, None: the wanted margin everywhere), ``near`` and
    ``because``."""

    least: float
    where: str | None
    near: tuple[float, float] | None
    because: str | None

    def as_dict(self) -> dict[str, object]:
        return {"least": self.least, "at": self.where,
                "near": None if self.near is None else list(self.near),
                "because": self.because}


@dataclass(frozen=True)
class Margins:
    """The margin of every obstacle and of each of the area's edges (m).

    ``adaptive``: reduced where the water does not allow the ``wanted`` one (the default);
    else the scenario's own ``planner.margin``, everywhere."""

    wanted: float
    adaptive: bool
    obstacles: tuple[float, ...]
    edges: tuple[float, float, float, float]  # x_min, x_max, y_min, y_max sides
    limits: dict[str, Limit]  # "obstacles[i]" or "the x_min edge" -> why reduced
    # Why the margin was dropped altogether (the map planned only without it), if it was.
    dropped: str | None = None

    @staticmethod
    def none(count: int, dropped: str | None = None) -> Margins:
        return Margins(0.0, False, (0.0,) * count, (0.0,) * 4, {}, dropped)

    @property
    def uniform(self) -> float:
        """The margin the planner's disc carries itself: a margin given in the scenario,
        kept everywhere as the disc's own (0 when adaptive: the world is grown instead)."""
        return 0.0 if self.adaptive else self.wanted

    @property
    def any(self) -> bool:
        return any(self.obstacles) or any(self.edges)

    @property
    def least(self) -> tuple[float, str | None]:
        """The least margin kept, and where (None: the wanted one everywhere)."""
        values = [*self.obstacles, *self.edges]
        if not values or not self.limits:
            return self.wanted, None
        key = min(self.limits, key=lambda k: self.limits[k].margin)
        return min(values), key

    def describe(self) -> str:
        """One line: the margin kept, and the least where it is less."""
        if self.dropped:
            return f"margin dropped: {self.dropped}"
        least, where = self.least
        if where is None:
            return f"margin {self.wanted:.2f} m kept"
        limit = self.limits[where]
        return (f"margin {self.wanted:.2f} m kept except at {len(self.limits)} "
                f"place{'s' if len(self.limits) > 1 else ''}; least {least:.2f} m at {where} "
                f"near ({limit.near[0]:.1f}, {limit.near[1]:.1f}): {limit.because}")

    def area(self, area: Box) -> Box:
        """``area`` with each edge moved in by its margin (adaptive margins only)."""
        if not self.adaptive:
            return area
        return Box(area.x_min + self.edges[0], area.x_max - self.edges[1],
                   area.y_min + self.edges[2], area.y_max - self.edges[3])

    def world(self, world: World) -> World:
        """The world the front-end plans in: every obstacle grown by its margin, the area
        shrunk by the edges' (the world itself for a uniform margin, which the planner's
        disc carries)."""
        if not self.adaptive or not self.any:
            return world
        grown = tuple(grow(o, m) for o, m in zip(world.obstacles, self.obstacles, strict=True))
        return World(grown, self.area(world.area))

    def kept_along(self, poses: np.ndarray, world: World, length: float,
                   width: float) -> Kept:
        """The least clearance beyond the hull that the plan at ``poses`` ((N, 3), densely
        sampled) keeps from the real obstacles and the area's edges, capped at the wanted
        margin, and where and why it is less."""
        best = Kept(self.wanted, None, None, None)
        if len(poses):
            index, clearance = world.hulls_nearest(poses, length, width)
            k = int(np.argmin(clearance))  # the first of the least, as a scan finds it
            if clearance[k] < best.least:
                key = f"obstacles[{index[k]}]"
                best = Kept(float(clearance[k]), key, (float(poses[k, 0]), float(poses[k, 1])),
                            self._why(key))
        sides = _side_margins_many(poses, length, width, world.area)
        for side in range(4):
            k = int(np.argmin(sides[side]))
            if sides[side][k] < best.least:
                key = f"the {_SIDES[side]} edge"
                best = Kept(float(sides[side][k]), key,
                            (float(poses[k, 0]), float(poses[k, 1])), self._why(key))
        return best

    def _why(self, key: str) -> str:
        if self.dropped:
            return "the margin was dropped"
        if key in self.limits:
            return self.limits[key].because
        return "a berth leg (held to the hull only)"

    def as_dict(self) -> dict[str, object]:
        least, where = self.least
        return {"wanted": self.wanted, "adaptive": self.adaptive, "least": least,
                "least_at": where, "dropped": self.dropped,
                "edges": dict(zip(_SIDES, self.edges, strict=True)),
                "reduced": [{"where": k, "margin": v.margin, "because": v.because,
                             "near": list(v.near)} for k, v in self.limits.items()]}


def grow(obstacle: Obstacle, margin: float) -> Obstacle:
    """``obstacle`` grown by ``margin`` on every side (:meth:`Obstacle.grown`: a cuboid's
    corners stay square, a little more than the margin there)."""
    return obstacle.grown(margin)


def _edge_gaps(obstacle: Obstacle, area: Box) -> list[tuple[int, float, tuple[float, float]]]:
    """(side, width, near) of the water between ``obstacle`` and each of the area's edges."""
    reach = obstacle.bounds()
    cx, cy = obstacle.center
    return [(0, reach[0] - area.x_min, (area.x_min, cy)),
            (1, area.x_max - reach[1], (area.x_max, cy)),
            (2, reach[2] - area.y_min, (cx, area.y_min)),
            (3, area.y_max - reach[3], (cx, area.y_max))]


def plan_margins(scenario: Scenario, world: World, disc: float) -> Margins:
    """The margins for ``scenario`` (see the module docstring); ``disc`` is the radius the
    planner keeps its centre clear by with no margin (hull, allowance and route slack)."""
    count = len(world.obstacles)
    given = scenario.planner.margin
    if given is not None:
        return Margins(given, False, (given,) * count, (given,) * 4, {})
    if scenario.corridors is not None:  # the user's own corridors say where to sail
        return Margins.none(count)
    wanted = DEFAULT_MARGIN
    v = scenario.vessel
    edge = edge_radius(v, 0.0)
    obstacles = [wanted] * count
    edges = [wanted] * 4
    limits: dict[str, Limit] = {}

    def cap(key: str, index: int, is_edge: bool, value: float, because: str,
            near: tuple[float, float]) -> None:
        value = max(0.0, value)
        store = edges if is_edge else obstacles
        if value < store[index]:
            store[index] = value
            limits[key] = Limit(value, because, (float(near[0]), float(near[1])))

    # The ends: what the planner could start from (or end at) without a margin, it still can.
    for name, pose in (("start", scenario.start), ("goal", scenario.goal)):
        p = np.array(pose.xy)
        if not (world.area.shrunk(edge).contains(p) and world.disc_free(p, disc)):
            continue  # a berth: its straight leg is held to the hull, not the margin
        for i in world.box_hits(Box(p[0], p[0], p[1], p[1]), disc + wanted):
            room = float(point_signed_distance(world.obstacles[i], [p])[0]) - disc - _GIVE
            cap(f"obstacles[{i}]", i, False, room, f"the {name} lies "
                f"{room + disc + _GIVE:.2f} m from it", pose.xy)
        hull = _side_margins(pose, v.length, v.width, world.area)
        centre = (p[0] - world.area.x_min, world.area.x_max - p[0], p[1] - world.area.y_min,
                  world.area.y_max - p[1])
        for side in range(4):
            room = min(hull[side], centre[side] - edge) - _GIVE
            cap(f"the {_SIDES[side]} edge", side, True, room,
                f"the {name}'s hull is {hull[side]:.2f} m from it", pose.xy)

    # Passages: each side keeps at most PASSAGE_SHARE of the spare room.
    need = 2.0 * disc
    reach = need + wanted / PASSAGE_SHARE
    for width, i, j, near in world.gaps(reach, 0.0):
        if j < 0 or width < need:
            continue
        room = PASSAGE_SHARE * (width - need)
        because = f"a {width:.2f} m passage to obstacles[{j}]"
        cap(f"obstacles[{i}]", i, False, room, because, near)
        cap(f"obstacles[{j}]", j, False, room, f"a {width:.2f} m passage to obstacles[{i}]",
            near)
    need_edge = disc + edge
    for i, o in enumerate(world.obstacles):
        for side, width, near in _edge_gaps(o, world.area):
            if not need_edge <= width < need_edge + wanted / PASSAGE_SHARE:
                continue
            room = PASSAGE_SHARE * (width - need_edge)
            cap(f"obstacles[{i}]", i, False, room,
                f"a {width:.2f} m passage to the {_SIDES[side]} edge", near)
            cap(f"the {_SIDES[side]} edge", side, True, room,
                f"a {width:.2f} m passage to obstacles[{i}]", near)
    margins = Margins(wanted, True, tuple(obstacles), (edges[0], edges[1], edges[2], edges[3]),
                      limits)
    return _square_corners(margins, world, need)


def _square_corners(margins: Margins, world: World, need: float) -> Margins:
    """``margins`` reduced further where a grown cuboid's square corner reaches further into
    a passage than its margin: the grown gap must keep half the spare room."""
    obstacles = list(margins.obstacles)
    limits = dict(margins.limits)
    # Two square corners close a gap by at most 2 sqrt(2) x the margin: wider gaps keep half.
    reach = need + 2.0 * math.sqrt(2.0) * margins.wanted / (1.0 - 2.0 * PASSAGE_SHARE)
    pairs = [(w, i, j, near) for w, i, j, near in world.gaps(reach, 0.0)
             if j >= 0 and w >= need]
    for _ in range(8):
        grown = World(tuple(grow(o, m) for o, m in zip(world.obstacles, obstacles,
                                                       strict=True)), world.area)
        crowded = False
        for width, i, j, near in pairs:
            left = _pair_gap(grown, i, j)
            if left < need + (1.0 - 2.0 * PASSAGE_SHARE) * (width - need) - 1e-9:
                crowded = True
                for k, other in ((i, j), (j, i)):
                    obstacles[k] *= 0.7
                    limits[f"obstacles[{k}]"] = Limit(
                        obstacles[k], f"a {width:.2f} m passage to obstacles[{other}]", near)
        if not crowded:
            break
    else:
        for width, i, j, near in pairs:
            for k, other in ((i, j), (j, i)):
                obstacles[k] = 0.0
                limits[f"obstacles[{k}]"] = Limit(
                    0.0, f"a {width:.2f} m passage to obstacles[{other}]", near)
    return replace(margins, obstacles=tuple(obstacles), limits=limits)


def _pair_gap(world: World, i: int, j: int) -> float:
    """The width of water between obstacles ``i`` and ``j`` of ``world``."""
    return obstacles_signed_distance(world.obstacles[i], world.obstacles[j])


def _side_margins_many(poses: np.ndarray, length: float, width: float,
                       area: Box) -> tuple[np.ndarray, ...]:
    """How far the hull at each of ``poses`` ((N, 3)) stays inside each of the area's sides:
    four arrays (x_min, x_max, y_min, y_max sides)."""
    c = hull_corners(poses, length, width)
    return (c[..., 0].min(axis=1) - area.x_min, area.x_max - c[..., 0].max(axis=1),
            c[..., 1].min(axis=1) - area.y_min, area.y_max - c[..., 1].max(axis=1))


def _side_margins(pose: Pose, length: float, width: float, area: Box) -> tuple[float, ...]:
    """How far the hull at ``pose`` stays inside each of the area's sides."""
    sides = _side_margins_many(np.array([[pose.x, pose.y, pose.heading]]), length, width, area)
    return tuple(float(s[0]) for s in sides)

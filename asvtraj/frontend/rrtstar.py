"""RRT*, written out (Karaman & Frazzoli 2011, "Sampling-based algorithms for optimal motion
planning", Alg. 6; the paper's Algorithm 1), with the informed variant of Gammell et al. 2014.

The planner knows nothing of obstacles: it asks a :class:`FreeSpace` whether a point or a
straight move is free, as OMPL's planners ask their state-validity checker and motion
validator. :class:`asvtraj.world.space.DiscSpace` (a disc whose moves sweep a capsule) is the
production space; the tests pass small fakes.

Terms: a *node* is a tree vertex (a point); an *edge* joins a node to its parent; the *cost*
of a node is the length of its tree path from the start; an *iteration* is one sample.

When to stop: with ``settings.iterations`` given, after exactly that many samples (or at the
time budget). Otherwise RRT* runs until a solution exists and has stopped improving: less than
:data:`SETTLED` (0.5 %) better over the last *stretch* of iterations, within a cap the caller
derives from the map (:func:`iteration_cap`) and the optional time budget. The stretch is at
least :data:`STRETCH_MIN`, as many as the first solution took, and
:data:`STRETCH_PER_OBSTACLE` per obstacle (``obstacles``): what the route gains after the
search is which side of each obstacle it passes (the tightening then makes it taut), so a
cluttered map is searched for longer, and a map of a few obstacles stops as soon as it
settles. (A fixed stretch stopped a 600 m map of 600 obstacles at 2,240 iterations, its route
0.5 % longer than OMPL's InformedRRT* in the same time; bench/scale.py.) Before any sampling,
the straight line from start to goal is tried: when it is free it is the optimum, and RRT* is
not run at all.

Neighbour queries go through :class:`NeighbourIndex`: a scipy ``cKDTree`` over most nodes,
rebuilt whenever the nodes added since the last build (kept in a small brute-force buffer)
exceed a sixteenth of the tree, so a query costs O(log n) plus a short vectorised scan, and
rebuilds cost O(log n) per node amortised.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.errors import Status
from asvtraj.frontend.sampling import NeighbourIndex, Sampler, WaterRegion, WaterSampler
from asvtraj.geometry.shapes import Box, PointLike
from asvtraj.scenario.records import PlannerSettings

# gamma = REWIRE_FACTOR x its theoretical lower bound (any factor > 1 keeps RRT* asymptotically
# optimal). OMPL's radius variant uses 1.1; at 2 the paper map reaches 1 % of its optimum in a
# third of the iterations (bench/frontend.py), so that is our default (`planner.rewire_factor`).
REWIRE_FACTOR = 2.0
STEP_BACKOFF = 4  # a blocked move is halved up to three times before it is given up
GOAL_TOLERANCE = 1e-9  # m; a node this close to the goal is the goal
SETTLED = 0.005  # a solution that improved less than this share over the stretch is final
STRETCH_MIN = 500  # iterations: the stretch the improvement is measured over is at least this,
STRETCH_PER_OBSTACLE = 10  # and this many per obstacle
CAP_MIN = 5_000  # iterations: the automatic cap is at least this,
CAP_PER_CELL = 20  # plus this many per step x step cell of the sampled area,
CAP_PER_OBSTACLE = 20  # plus this many per obstacle,
CAP_MAX = 200_000  # and at most this


class FreeSpace(Protocol):
    """What RRT* needs to know about the world (OMPL: StateValidityChecker + MotionValidator)."""

    @property
    def bounds(self) -> Box: ...

    def is_free(self, point: PointLike) -> bool: ...

    def segment_free(self, a: PointLike, b: PointLike) -> bool: ...


@dataclass(frozen=True)
class RrtResult:
    """Outcome of one RRT* run.

    ``status``: ``ok`` (a path was found), ``no_path`` (none within the budget),
    ``invalid_start`` or ``invalid_goal`` (the point itself is not free).
    ``path``: (N, 2) start -> goal, empty when there is none. ``nodes`` (n, 2) and
    ``parents`` (n,) (-1 for the root) describe the final tree. ``best_costs[i]`` is the best
    path cost after iteration ``i + 1`` (inf before the first solution) and
    ``iteration_s[i]`` the seconds elapsed by then (for time-to-quality benchmarks).
    """

    status: Status
    path: NDArray[np.float64]
    cost: float
    nodes: NDArray[np.float64]
    parents: NDArray[np.int64]
    iterations: int
    best_costs: NDArray[np.float64]
    first_solution_iteration: int | None
    elapsed_s: float
    gamma: float
    edge_checks: int = 0
    iteration_s: NDArray[np.float64] = field(default_factory=lambda: np.empty(0))
    stopped: str = "iterations"  # why: straight line | settled | iterations | cap | time budget
    cap: int = 0  # the most iterations it was allowed
    step: float = 0.0  # m, the longest edge it grew
    sampling: str = "area"  # where it sampled: the bounds ("area") or the "free water"

    @property
    def edges(self) -> NDArray[np.float64]:
        """(n - 1, 2, 2) tree edges as (parent point, child point), for plotting."""
        child = np.nonzero(self.parents >= 0)[0]
        return np.stack([self.nodes[self.parents[child]], self.nodes[child]], axis=1)


def rewire_gamma(free_area: float, rewire_factor: float = REWIRE_FACTOR) -> float:
    """gamma for the near radius r(n) = gamma * (log n / n)^(1/d), d = 2.

    Karaman & Frazzoli (2011, Thm. 38): gamma > (2 (1 + 1/d) mu(X_free) / zeta_d)^(1/d), with
    zeta_d the volume of the unit d-ball. In the plane zeta_2 = pi, so
    gamma* = sqrt(3 mu(X_free) / pi); we use ``rewire_factor`` times that, as OMPL does
    (with 1.1 by default there).
    """
    return rewire_factor * math.sqrt(2.0 * (1.0 + 1.0 / 2.0) * free_area / math.pi)


def estimate_free_area(space: FreeSpace, resolution: int = 20) -> float:
    """mu(X_free) from a fixed ``resolution`` x ``resolution`` grid of ``is_free`` probes.

    Deterministic (no random numbers) and uses only the FreeSpace interface.
    """
    b = space.bounds
    if b.is_empty or b.width * b.height == 0.0:
        return 0.0
    xs = b.x_min + (np.arange(resolution) + 0.5) * b.width / resolution
    ys = b.y_min + (np.arange(resolution) + 0.5) * b.height / resolution
    free = sum(space.is_free((x, y)) for x in xs for y in ys)
    return b.width * b.height * free / resolution**2


def default_step(bounds: Box, obstacles: int = 0, covered: float = 0.0,
                 radius: float = 0.0) -> float:
    """Longest edge when the scenario gives none: a tenth of the area's diagonal, or, in
    clutter, the mean free path of the planner's disc if that is shorter.

    ``obstacles`` of total area ``covered`` (m^2) in the bounds: with n per m^2 and a mean
    width D = 2 sqrt(covered / (n pi)), a disc of ``radius`` runs on average
    1 / (n (D + 2 radius)) before it meets one (the free path of kinetic theory), so longer
    moves would mostly be blocked.
    """
    step = 0.1 * math.hypot(bounds.width, bounds.height)
    area = bounds.width * bounds.height
    if obstacles and area > 0.0:
        density = obstacles / area
        width = 2.0 * math.sqrt(covered / (obstacles * math.pi))
        step = min(step, 1.0 / (density * (width + 2.0 * radius)))
    return step


def iteration_cap(bounds: Box, step: float, obstacles: int) -> int:
    """The most iterations the automatic rule may take: :data:`CAP_MIN`, plus
    :data:`CAP_PER_CELL` per ``step`` x ``step`` cell of the bounds and
    :data:`CAP_PER_OBSTACLE` per obstacle, at most :data:`CAP_MAX`."""
    cells = bounds.width * bounds.height / max(step * step, 1e-12)
    return int(min(CAP_MAX, CAP_MIN + CAP_PER_CELL * cells + CAP_PER_OBSTACLE * obstacles))


@dataclass
class _Tree:
    """Mutable planner state; lives only inside :func:`plan_path`."""

    capacity: int
    points: NDArray[np.float64] = field(init=False)
    parent: NDArray[np.int64] = field(init=False)
    cost: NDArray[np.float64] = field(init=False)
    children: list[list[int]] = field(default_factory=list)
    n: int = 0

    def __post_init__(self) -> None:
        self.points = np.empty((self.capacity, 2))
        self.parent = np.full(self.capacity, -1, dtype=np.int64)
        self.cost = np.full(self.capacity, math.inf)

    def add(self, point: NDArray[np.float64], parent: int, cost: float) -> int:
        i = self.n
        self.points[i] = point
        self.parent[i] = parent
        self.cost[i] = cost
        self.children.append([])
        if parent >= 0:
            self.children[parent].append(i)
        self.n += 1
        return i

    def reparent(self, node: int, new_parent: int, new_cost: float) -> None:
        """Move ``node`` under ``new_parent`` and lower its subtree's costs to match."""
        self.children[int(self.parent[node])].remove(node)
        self.children[new_parent].append(node)
        self.parent[node] = new_parent
        delta = self.cost[node] - new_cost
        stack = [node]
        while stack:
            k = stack.pop()
            self.cost[k] -= delta
            stack.extend(self.children[k])

    def path_to(self, node: int) -> NDArray[np.float64]:
        out = []
        while node >= 0:
            out.append(self.points[node])
            node = int(self.parent[node])
        return np.array(out[::-1])


@dataclass
class _Search:
    """One RRT* search in progress: the tree, its index, and the goal node once reached."""

    space: FreeSpace
    goal: NDArray[np.float64]
    settings: PlannerSettings
    sampler: Sampler
    step: float
    gamma: float
    tree: _Tree
    index: NeighbourIndex
    goal_node: int = -1
    first_solution: int | None = None
    checks: int = 0

    @property
    def best_cost(self) -> float:
        return float(self.tree.cost[self.goal_node]) if self.goal_node >= 0 else math.inf

    def free(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
        self.checks += 1
        return self.space.segment_free(a, b)

    def iterate(self, iteration: int) -> None:
        """One sample: steer, choose the parent, insert, rewire (Karaman & Frazzoli, Alg. 6)."""
        tree, g = self.tree, self.goal
        # Sample: the goal (goal bias, until a path exists), the informed set, or uniform.
        bias, x_rand = self.sampler.uniform(searching=self.goal_node < 0)
        if self.goal_node < 0 and bias < self.settings.goal_bias:
            x_rand = g
        elif self.goal_node >= 0 and self.settings.variant == "informed":
            x_rand = self.sampler.informed(self.best_cost)
        # Steer from the nearest node by at most `step`.
        n = tree.n
        nearest = self.index.nearest(x_rand, n)
        x_near = tree.points[nearest]
        d = math.hypot(x_rand[0] - x_near[0], x_rand[1] - x_near[1])
        if d < 1e-12:
            return
        x_new = x_rand if d <= self.step else x_near + (self.step / d) * (x_rand - x_near)
        is_goal = math.hypot(x_new[0] - g[0], x_new[1] - g[1]) <= GOAL_TOLERANCE
        if is_goal:
            if self.goal_node >= 0:
                return  # the goal is in the tree already; rewiring improves it
            x_new = g
        d = math.hypot(x_new[0] - x_near[0], x_new[1] - x_near[1])  # the move's length
        # A blocked move is shortened (halved, at most STEP_BACKOFF times) before it is given
        # up: in clutter, and with moves whose whole bounding box must be clear, full-length
        # steps would rarely succeed and the tree would stall.
        for _ in range(STEP_BACKOFF):
            if self.free(x_near, x_new):
                break
            x_new = 0.5 * (x_near + x_new)
            is_goal = False
            d = 0.5 * d
        else:
            return
        if d < 1e-9:
            return
        # Choose the parent: the cheapest near node with a free edge, checked lazily in order
        # of cost so that most candidates need no collision check.
        radius = min(self.gamma * math.sqrt(math.log(n + 1) / (n + 1)), self.step)
        near = self.index.within(x_new, radius, n)
        dist = np.linalg.norm(tree.points[near] - x_new, axis=1)
        through = tree.cost[near] + dist
        parent, parent_cost = nearest, float(tree.cost[nearest]) + d
        for k in np.argsort(through):
            if through[k] >= parent_cost:
                break
            j = int(near[k])
            if j != nearest and self.free(tree.points[j], x_new):
                parent, parent_cost = j, float(through[k])
                break
        new = tree.add(x_new, parent, parent_cost)
        if is_goal:
            self.goal_node, self.first_solution = new, iteration
        # Rewire: near nodes that get cheaper through the new node move under it (only the
        # ones that would get cheaper are collision-checked).
        through_new = parent_cost + dist
        for k in np.nonzero(through_new < tree.cost[near] - 1e-12)[0]:
            j = int(near[k])
            # (re-checked: an earlier rewire in this loop may have lowered j's cost)
            if j != parent and through_new[k] < tree.cost[j] - 1e-12 \
                    and self.free(x_new, tree.points[j]):
                tree.reparent(j, new, float(through_new[k]))


def plan_path(space: FreeSpace, start: ArrayLike, goal: ArrayLike, settings: PlannerSettings,
              rng: np.random.Generator, stop_at_cost: float | None = None,
              cap: int = CAP_MIN, step: float | None = None, obstacles: int = 0,
              water: WaterRegion | None = None, channel_share: float = 0.0) -> RrtResult:
    """Run RRT* from ``start`` to ``goal`` (see the module docstring for when it stops;
    ``cap`` bounds the automatic rule, ``stop_at_cost`` stops at a path that cheap, as OMPL's
    cost threshold does; ``obstacles``, the map's obstacle count, lengthens its stretch).
    ``step`` (or ``settings.step``, or :func:`default_step`) is the longest edge. With
    ``water``, samples are drawn uniformly in it rather than in the bounds, ``channel_share``
    of them in its channel until a path is found (:class:`~asvtraj.frontend.sampling.WaterSampler`),
    and mu(X_free) is its area. Deterministic for a given ``rng`` state when no time budget
    is set."""
    started = time.perf_counter()
    s = np.asarray(start, dtype=float)[:2].copy()
    g = np.asarray(goal, dtype=float)[:2].copy()
    bounds = space.bounds
    free_area = estimate_free_area(space) if water is None else water.area
    gamma = rewire_gamma(free_area, settings.rewire_factor)
    sampling = "area" if water is None else "free water"
    step = step if step is not None else (settings.step if settings.step is not None
                                          else default_step(bounds))

    def done(status: Status, path: NDArray[np.float64], stopped: str,
             nodes: NDArray[np.float64], parents: NDArray[np.int64]) -> RrtResult:
        cost = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) \
            else math.inf
        return RrtResult(status=status, path=path, cost=cost, nodes=nodes, parents=parents,
                         iterations=0, best_costs=np.empty(0), first_solution_iteration=None,
                         elapsed_s=time.perf_counter() - started, gamma=gamma, stopped=stopped,
                         cap=0, step=step, edge_checks=1 if len(path) else 0,
                         sampling=sampling)

    if not space.is_free(s):
        return done(Status.INVALID_START, np.empty((0, 2)), "invalid start", np.empty((0, 2)),
                    np.empty(0, np.int64))
    if not space.is_free(g):
        return done(Status.INVALID_GOAL, np.empty((0, 2)), "invalid goal", np.empty((0, 2)),
                    np.empty(0, np.int64))
    if space.segment_free(s, g):  # the straight line is free: it is the optimum
        line = np.vstack([s, g])
        return done(Status.OK, line, "straight line", line, np.array([-1, 0]))

    budget = settings.iterations if settings.iterations is not None else cap
    tree = _Tree(capacity=budget + 2)
    tree.add(s, -1, 0.0)
    search = _Search(space=space, goal=g, settings=settings,
                     sampler=Sampler(bounds, s, g, rng) if water is None else
                     WaterSampler(bounds, s, g, rng, water, channel_share), step=step,
                     gamma=gamma, tree=tree,
                     index=NeighbourIndex(tree.points))
    best_costs = np.full(budget, math.inf)
    stamps = np.zeros(budget)
    deadline = None if settings.time_budget_s is None else started + settings.time_budget_s
    done_iterations, stopped = 0, "iterations" if settings.iterations is not None else "cap"
    for i in range(budget):
        if deadline is not None and i % 32 == 0 and time.perf_counter() > deadline:
            stopped = "time budget"
            break
        search.iterate(i + 1)
        best_costs[i] = search.best_cost
        stamps[i] = time.perf_counter() - started
        done_iterations = i + 1
        if stop_at_cost is not None and best_costs[i] <= stop_at_cost:
            stopped = "cost threshold"
            break
        if settings.iterations is None and search.first_solution is not None \
                and i % 32 == 31:
            stretch = max(STRETCH_MIN, search.first_solution, STRETCH_PER_OBSTACLE * obstacles)
            if i + 1 - search.first_solution >= stretch \
                    and best_costs[i - stretch] - best_costs[i] < SETTLED * best_costs[i]:
                stopped = "settled"
                break

    n = tree.n
    reached = search.goal_node >= 0
    return RrtResult(
        status=Status.OK if reached else Status.NO_PATH,
        path=tree.path_to(search.goal_node) if reached else np.empty((0, 2)),
        cost=search.best_cost, nodes=tree.points[:n].copy(), parents=tree.parent[:n].copy(),
        iterations=done_iterations, best_costs=best_costs[:done_iterations],
        first_solution_iteration=search.first_solution,
        elapsed_s=time.perf_counter() - started, gamma=gamma, edge_checks=search.checks,
        iteration_s=stamps[:done_iterations], stopped=stopped, cap=budget, step=step,
        sampling=sampling)

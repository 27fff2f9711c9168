"""How the RRT* grows its tree: the neighbour index (a KD-tree with a small brute-force
buffer, rebuilt as the tree doubles) and the samplers (uniform in the bounds, the goal bias,
and the informed ellipse of Gammell et al. 2014; or uniform in the free water, a share of
them in the channel to the goal), each drawing from the run's own ``numpy.random.Generator``.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from asvtraj.geometry.shapes import Box, PointLike


class NeighbourIndex:
    """Nearest and radius queries over a growing point set (see the module docstring)."""

    def __init__(self, points: NDArray[np.float64]):
        self._points = points  # the planner's node array (grows in place; we read a prefix)
        self._tree: cKDTree | None = None
        self._built = 0  # nodes [0, built) are in the tree, [built, n) in the buffer

    def _maybe_rebuild(self, n: int) -> None:
        if n - self._built > max(64, self._built // 16):
            self._tree = cKDTree(self._points[:n])
            self._built = n

    def nearest(self, x: NDArray[np.float64], n: int) -> int:
        self._maybe_rebuild(n)
        best, best_d = -1, math.inf
        if self._tree is not None:
            best_d, best = self._tree.query(x)
        if n > self._built:
            buf = self._points[self._built:n]
            d2 = np.einsum("ij,ij->i", buf - x, buf - x)
            j = int(np.argmin(d2))
            if d2[j] < best_d * best_d:
                best = self._built + j
        return int(best)

    def within(self, x: NDArray[np.float64], radius: float, n: int) -> NDArray[np.int64]:
        self._maybe_rebuild(n)
        found = []
        if self._tree is not None:
            found.append(np.asarray(self._tree.query_ball_point(x, radius), dtype=np.int64))
        if n > self._built:
            buf = self._points[self._built:n]
            d2 = np.einsum("ij,ij->i", buf - x, buf - x)
            found.append(np.nonzero(d2 <= radius * radius)[0].astype(np.int64) + self._built)
        return np.concatenate(found) if found else np.empty(0, dtype=np.int64)


class Region(Protocol):
    """Where uniform samples fall: a point for each row of uniform numbers in [0, 1)
    (:class:`asvtraj.frontend.water.Triangles`, the channel's
    :class:`asvtraj.frontend.water.Along`)."""

    def point(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """The point of the uniform numbers ``u``."""
        ...


class WaterRegion(Region, Protocol):
    """The free water the tree may grow in, its area (mu(X_free)), and the channel to the
    goal through it (:class:`asvtraj.frontend.water.Water`)."""

    @property
    def area(self) -> float: ...

    @property
    def channel(self) -> Region | None: ...

    def contains(self, point: PointLike) -> bool: ...


class Sampler:
    """Uniform samples of the bounds, or of the informed ellipse once a path is known.

    Random numbers are drawn from the generator in fixed blocks, so a run is a pure function
    of the seed, whatever the timing.
    """

    BLOCK = 1024
    COLUMNS = 3  # random numbers a sample

    def __init__(self, bounds: Box, start: NDArray[np.float64], goal: NDArray[np.float64],
                 rng: np.random.Generator):
        self.bounds = bounds
        self.start, self.goal = start, goal
        self.rng = rng
        self._u = np.empty((0, 3))
        self._k = 0
        self.c_min = float(np.linalg.norm(goal - start))
        self.centre = 0.5 * (start + goal)
        d = (goal - start) / max(self.c_min, 1e-12)
        self.rot = np.array([[d[0], -d[1]], [d[1], d[0]]])  # ellipse x-axis along start->goal

    def _next(self) -> NDArray[np.float64]:
        if self._k >= len(self._u):
            self._u = self.rng.random((self.BLOCK, self.COLUMNS))
            self._k = 0
        u: NDArray[np.float64] = self._u[self._k]
        self._k += 1
        return u

    def uniform(self, searching: bool = True) -> tuple[float, NDArray[np.float64]]:
        """(a number in [0, 1) for the goal-bias draw, a point of the bounds); ``searching``:
        no path is known yet (this sampler draws the same either way)."""
        u = self._next()
        b = self.bounds
        return float(u[0]), np.array([b.x_min + u[1] * b.width, b.y_min + u[2] * b.height])

    def _radii(self, c_best: float) -> tuple[float, float]:
        """The informed ellipse's semi-axes for a path of length ``c_best``."""
        return 0.5 * c_best, 0.5 * math.sqrt(max(c_best * c_best - self.c_min * self.c_min,
                                                 0.0))

    def _in_ellipse(self, u: NDArray[np.float64], r1: float, r2: float) -> NDArray[np.float64]:
        """The point of ``u[1]``, ``u[2]`` uniform in the ellipse."""
        radius, theta = math.sqrt(u[1]), 2.0 * math.pi * u[2]
        local = np.array([r1 * radius * math.cos(theta), r2 * radius * math.sin(theta)])
        x: NDArray[np.float64] = self.centre + self.rot @ local
        return x

    def informed(self, c_best: float) -> NDArray[np.float64]:
        """A uniform sample of {x : |x - start| + |x - goal| <= c_best} within the bounds."""
        r1, r2 = self._radii(c_best)
        b = self.bounds
        if math.pi * r1 * r2 >= b.width * b.height:  # ellipse no smaller than the bounds
            return self.uniform()[1]
        for _ in range(100):
            x = self._in_ellipse(self._next(), r1, r2)
            if b.contains(x):
                return x
        return self.uniform()[1]


class WaterSampler(Sampler):
    """Uniform samples of the free water instead of the bounds (the maps that are mostly
    obstacles, :data:`asvtraj.frontend.water.FREE_SHARE_MAX`): the free space the RRT*'s
    asymptotic optimality asks to be sampled with a density bounded below, sampled with a
    constant one. Before the first path, a share ``channel_share`` of the samples falls in
    the channel the connectivity check found (as the goal bias draws the goal), the rest in
    all the water; the informed set is the ellipse's part of the water."""

    COLUMNS = 5  # the goal-bias draw, the channel draw, and a point of the triangles

    def __init__(self, bounds: Box, start: NDArray[np.float64], goal: NDArray[np.float64],
                 rng: np.random.Generator, water: WaterRegion, channel_share: float):
        super().__init__(bounds, start, goal, rng)
        self.water = water
        self.channel_share = channel_share if water.channel is not None else 0.0

    def uniform(self, searching: bool = True) -> tuple[float, NDArray[np.float64]]:
        u = self._next()
        channel = self.water.channel
        region: Region = self.water
        if channel is not None and searching and u[1] < self.channel_share:
            region = channel
        return float(u[0]), region.point(u[2:])

    def informed(self, c_best: float) -> NDArray[np.float64]:
        """A uniform sample of the ellipse's part of the water: drawn in the smaller of the
        two and kept when it lies in the other."""
        r1, r2 = self._radii(c_best)
        ellipse = math.pi * r1 * r2 < self.water.area
        for _ in range(100):
            u = self._next()
            if ellipse:
                x = self._in_ellipse(u, r1, r2)
                if self.water.contains(x):
                    return x
            else:
                x = self.water.point(u[2:])
                if math.dist(x, self.start) + math.dist(x, self.goal) <= c_best:
                    return x
        return self.uniform(searching=False)[1]

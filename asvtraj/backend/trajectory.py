"""The answer of the back-end: a trajectory you sample at any time.

Terminology (after Drake's ``PiecewisePolynomial``): a *segment* is the part between two
consecutive route points; a *knot* is a collocation point; an *interval* lies between two
consecutive knots of one segment. Knot times are absolute (seconds since the start); the last
knot of segment i and the first of segment i + 1 share a time and a state.

Interpolation is the one the trapezoidal scheme implies (Kelly 2017, Sec. 3.4): controls
(thrusts) are linear in each interval, and states are quadratic,

    x(t_k + s) = x_k + f_k s + (f_{k+1} - f_k) s^2 / (2 h),   0 <= s <= h,

where f_k is the state derivative the dynamics give at knot k. Sampling outside
[t_start, t_end] raises; nothing is extrapolated silently.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SegmentTrajectory:
    """One segment's knots. Shapes: ``t`` (n,), ``x`` (n, 6) [x y psi u v r], ``F`` (n, 2)
    [F1 F2], ``xdot`` (n, 6) (the dynamics at the knots), ``tau`` (n, 2) [tau_u tau_r]."""

    t: Array
    x: Array
    F: Array
    xdot: Array
    tau: Array

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def nu_dot(self) -> Array:
        """(n, 3) accelerations [u_dot v_dot r_dot] at the knots."""
        return self.xdot[:, 3:6]

    def _locate(self, t: Array) -> tuple[NDArray[np.int64], Array, Array]:
        k = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        h = self.t[k + 1] - self.t[k]
        return k, t - self.t[k], h

    def sample(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """States (m, 6), thrusts (m, 2) and tau (m, 2) at times ``t`` (m,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.size and (t.min() < self.t[0] - 1e-9 or t.max() > self.t[-1] + 1e-9):
            raise ValueError(f"time outside the segment [{self.t[0]:.6g}, {self.t[-1]:.6g}] s")
        k, s, h = self._locate(t)
        f0, f1 = self.xdot[k], self.xdot[k + 1]
        x = self.x[k] + f0 * s[:, None] + (f1 - f0) * (s * s / (2.0 * h))[:, None]
        w = (s / h)[:, None]
        F = (1.0 - w) * self.F[k] + w * self.F[k + 1]  # noqa: N806
        tau = (1.0 - w) * self.tau[k] + w * self.tau[k + 1]
        return x, F, tau

    def dense_times(self, per_interval: int) -> Array:
        """``per_interval`` evenly spaced times in each interval, both ends included."""
        pieces = [np.linspace(a, b, per_interval + 1)[:-1] for a, b in zip(self.t[:-1],
                                                                           self.t[1:],
                                                                           strict=True)]
        return np.concatenate([*pieces, self.t[-1:]])


@dataclass(frozen=True)
class Trajectory:
    """The whole plan: its segments, in order."""

    segments: tuple[SegmentTrajectory, ...]

    @property
    def t_start(self) -> float:
        return float(self.segments[0].t[0])

    @property
    def t_end(self) -> float:
        return float(self.segments[-1].t[-1])

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start

    @property
    def segment_times(self) -> list[float]:
        return [seg.duration for seg in self.segments]

    def resampled(self, intervals: Sequence[int]) -> Trajectory:
        """This trajectory sampled on ``intervals[s]`` equal intervals per segment (an
        initial guess on another grid: the derivatives are left out)."""
        out = []
        for seg, n in zip(self.segments, intervals, strict=True):
            if len(seg.t) == n + 1:
                out.append(seg)
                continue
            t = np.linspace(seg.t[0], seg.t[-1], n + 1)
            x, F, tau = seg.sample(t)  # noqa: N806
            out.append(SegmentTrajectory(t=t, x=x, F=F, xdot=np.zeros_like(x), tau=tau))
        return Trajectory(tuple(out))

    def knots(self) -> tuple[NDArray[np.int64], Array, Array, Array, Array, Array]:
        """All knots in time order: segment number (from 1), t, x, F, xdot, tau. Junction
        knots appear twice, once per segment, as in ``trajectory.csv``."""
        seg = np.concatenate([np.full(len(s.t), i + 1) for i, s in enumerate(self.segments)])
        t, x, F, xdot, tau = (np.concatenate([getattr(s, name) for s in self.segments])  # noqa: N806
                              for name in ("t", "x", "F", "xdot", "tau"))
        return seg, t, x, F, xdot, tau

    def sample(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """States (m, 6), thrusts (m, 2) and tau (m, 2) at times ``t`` (m,), any segment."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.size and (t.min() < self.t_start - 1e-9 or t.max() > self.t_end + 1e-9):
            raise ValueError(f"time outside the trajectory [{self.t_start:.6g}, "
                             f"{self.t_end:.6g}] s")
        ends = np.array([s.t[-1] for s in self.segments])
        which = np.minimum(np.searchsorted(ends, t, side="left"), len(self.segments) - 1)
        x = np.empty((t.size, 6))
        F = np.empty((t.size, 2))  # noqa: N806
        tau = np.empty((t.size, 2))
        for i, seg in enumerate(self.segments):
            mask = which == i
            if mask.any():
                x[mask], F[mask], tau[mask] = seg.sample(np.clip(t[mask], seg.t[0], seg.t[-1]))
        return x, F, tau

    def dense(self, per_interval: int = 10) -> tuple[Array, Array, Array, Array]:
        """Times, states, thrusts and tau sampled ``per_interval`` times per interval."""
        ts = np.concatenate([s.dense_times(per_interval) for s in self.segments])
        x, F, tau = self.sample(ts)  # noqa: N806
        return ts, x, F, tau

"""One NLP as it is being built: its variables and what every constraint family and cost
term reads (rockit's ``Stage`` while a method transcribes it).

:func:`asvtraj.backend.transcription.transcribe` makes one :class:`Transcript` per shape,
hands it to each family of :mod:`asvtraj.backend.families` and each term of
:mod:`asvtraj.backend.costs` in turn, and assembles what they return. Terms: a *segment* has
N *intervals* and N + 1 *knots*; consecutive segments share their junction knot.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

from asvtraj.backend.layout import Layout, Shape


@dataclass
class Transcript:
    """The variables of one NLP, as (rows, knots) matrices: states ``X`` (6, K) and thrusts
    ``F`` (2, K), each segment's time ``T`` (S,), and (among traffic) each segment's start
    after the first, its clock ``C`` (S - 1,); the dynamics at every knot, ``xdot`` (6, K),
    ``nu_dot`` (3, K) and ``tau`` (2, K); the parameters ``p`` by name."""

    shape: Shape
    layout: Layout
    X: ca.SX
    F: ca.SX
    T: ca.SX
    C: ca.SX
    xdot: ca.SX
    nu_dot: ca.SX
    tau: ca.SX
    p: dict[str, ca.SX]
    _knot_times: tuple[ca.SX, ca.SX] | None = field(default=None, repr=False)

    @property
    def knots(self) -> int:
        return self.layout.knots

    @property
    def first(self) -> tuple[int, ...]:
        """The first knot of each segment, then the last knot."""
        return self.layout.offsets

    def interval_starts(self, s: int) -> range:
        """The knots that start the intervals of segment ``s``."""
        first = self.layout.offsets
        return range(first[s], first[s] + self.shape.intervals[s])

    def half_steps(self, segment: int | None = None, rows: int = 6) -> ca.SX:
        """(rows, intervals): half of each interval's length, h / 2 = T[s] / (2 N), a column
        per interval of ``segment`` (None: of every segment). Fresh nodes per interval and per
        use, as a loop over the intervals makes them: the derivatives then sum in the same
        order as they always did, and the answers keep their last digits."""
        n = self.shape.intervals
        return ca.horzcat(*[ca.repmat(0.5 * dt, rows, 1)
                            for s in (range(self.shape.segments) if segment is None
                                      else [segment])
                            for dt in [self.T[s] / n[s]] for _ in range(n[s])])

    def knot_times(self) -> tuple[ca.SX, ca.SX]:
        """(1, K) each: every knot's time from the departure (the window's start time, a
        parameter, then following the free segment times: segment s's clock ``C[s - 1]``
        plus its elapsed share of ``T[s]``), and the length of the interval after it (the
        last knot: before it). A junction's interval before it is :meth:`junction_steps`'.
        Built on first use and shared (the traffic rows and the COLREGs rows read the same
        times)."""
        if self._knot_times is None:
            self._knot_times = _knot_times(self.shape, self.T, self.C, self.p["start_time"])
        return self._knot_times

    def junction_steps(self) -> tuple[tuple[int, ...], ca.SX]:
        """The knots where two segments meet (the first of each segment after the first),
        and (1, S - 1) the length of the interval before each: the last of the segment
        that ends there. (A row that needs the longer of a junction's two intervals holds
        one row for each rather than their maximum, which is not smooth where the two are
        equal: Ipopt then wanders about the kink.)"""
        n = self.shape.intervals
        knots = tuple(self.layout.offsets[1:self.shape.segments])
        steps = [self.T[s - 1] / n[s - 1] for s in range(1, self.shape.segments)]
        return knots, (ca.horzcat(*steps) if steps else ca.SX(1, 0))


def _knot_times(shape: Shape, T: ca.SX, C: ca.SX, t_start: ca.SX  # noqa: N803
                ) -> tuple[ca.SX, ca.SX]:
    S, n = shape.segments, shape.intervals  # noqa: N806
    times, steps = [], []
    for s in range(S):
        clock = t_start + (C[s - 1] if s > 0 else 0.0)
        h = T[s] / n[s]
        for j in range(n[s]):
            times.append(clock + h * j)
            steps.append(h)
    times.append(t_start + (C[S - 2] if S > 1 else 0.0) + T[S - 1])
    steps.append(T[S - 1] / n[S - 1])
    return ca.horzcat(*times), ca.horzcat(*steps)

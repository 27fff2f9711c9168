"""Solving a transcribed NLP with Ipopt (through CasADi), from one initial guess after another.

The solver's options are an argument (:class:`IpoptSettings`), as python-control's
``solve_ocp(..., minimize_method=...)`` takes them, not a module global: a benchmark compares
settings by passing them. One Ipopt instance is built per NLP shape and settings, and kept.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TypeAlias

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.layout import Nlp, Weights, Window
from asvtraj.errors import Status
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import Limits
from asvtraj.scenario.vessel import Vessel

Array = NDArray[np.float64]
MIN_SEGMENT_TIME = 0.05  # s
_CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# Out of time: another guess would most likely run as long, so the caller's fallback is next.
_OUT_OF_TIME = ("Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded")

Option: TypeAlias = bool | int | float | str  # the value of one CasADi or Ipopt option
IPOPT_OPTIONS: Mapping[str, Option] = MappingProxyType({
    "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
    "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-5, "ipopt.acceptable_iter": 10,
    "ipopt.mu_strategy": "adaptive", "error_on_fail": False,
    # A solve is given up after 60 s of its own CPU time, and 300 s on the clock: on a busy
    # machine a wall-clock minute ran out on a harbour solve that needs 25 s alone
    # (results/bench/settings.md); more for a large NLP (CPU_S_PER_KNOT_ITERATION).
    "ipopt.max_cpu_time": 60.0, "ipopt.max_wall_time": 300.0,
    # MUMPS' default column permutation (MC64) makes hard segments pathological: once Ipopt
    # regularises the KKT matrix heavily, the permuted factorisation runs out of workspace and
    # every later one allocates many times the memory (seconds per solve); without it the
    # answers agree to 1e-8 (results/bench/settings.md, bench/backend.py).
    "ipopt.mumps_permuting_scaling": 0,
})


# CPU seconds an Ipopt iteration may take per knot of its NLP before the CPU limit is raised
# above ipopt.max_cpu_time (IpoptSettings.for_segments): an iteration of Chelsea Piers' joint
# NLP among traffic (1,691 knots) took 0.30 s, 1.8e-4 s a knot, so the 60 s ran out at 200 of
# its 400 iterations; the limit is then the iterations, as on a small map, not the clock.
CPU_S_PER_KNOT_ITERATION = 2.0e-4


WARM_START: Mapping[str, Option] = MappingProxyType({
    "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4,
    "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6,
})


@dataclass(frozen=True)
class IpoptSettings:
    """Ipopt's options, and its iteration limits.

    The limits lie above what converged solves on random maps took
    (results/bench/settings.md); past them a solve is cheaper to give up on (the caller falls
    back on a joint solve, or on a warm start from the other objective,
    :mod:`asvtraj.backend.strategies`)."""

    options: Mapping[str, Option] = field(default_factory=lambda: dict(IPOPT_OPTIONS))
    max_iter_single: int = 200
    max_iter_multi: int = 400

    def key(self) -> tuple[object, ...]:
        return (tuple(sorted(self.options.items())), self.max_iter_single, self.max_iter_multi)

    def warm(self) -> IpoptSettings:
        """These settings for a solve started from a guess that already nearly satisfies the
        constraints (the front-end's timing among traffic, or an earlier answer): Ipopt's
        warm start, barrier and pushes small, so it does not first push the guess off the
        clearance rows it holds (the Imazu cases: about a third of the iterations)."""
        return replace(self, options={**self.options, **WARM_START})

    def for_segments(self, segments: int, knots: int = 0) -> dict[str, Option]:
        """The options of an NLP of ``segments`` segments and ``knots`` knots: its iteration
        limit, and a CPU (and wall-clock) limit raised to what that many iterations cost at
        :data:`CPU_S_PER_KNOT_ITERATION` where that is more than the options' own."""
        max_iter = self.max_iter_single if segments == 1 else self.max_iter_multi
        out = {**self.options, "ipopt.max_iter": max_iter}
        cpu, wall = out.get("ipopt.max_cpu_time"), out.get("ipopt.max_wall_time")
        need = max_iter * knots * CPU_S_PER_KNOT_ITERATION
        if isinstance(cpu, int | float) and need > cpu:
            out["ipopt.max_cpu_time"] = need
            if isinstance(wall, int | float):
                out["ipopt.max_wall_time"] = max(float(wall), need * float(wall) / cpu)
        return out


DEFAULT_SETTINGS = IpoptSettings()


@dataclass(frozen=True)
class SegmentSolution:
    """How one segment's (or, in joint mode, the whole route's) solve went."""

    index: int  # segment number from 1 (0: the joint NLP)
    status: Status  # ok or infeasible
    solver_status: str  # Ipopt's return status
    iterations: int
    solve_s: float
    attempts: int
    cost: float


class SolveFailed(Exception):
    """Raised by the solvers; the pipeline turns it into PlanningFailed."""

    def __init__(self, status: Status, segment: int, reason: str):
        super().__init__(reason)
        self.status, self.segment, self.reason = Status(status), segment, reason

    def __reduce__(self) -> tuple[type[SolveFailed], tuple[Status, int, str]]:
        # to cross to and from worker processes
        return SolveFailed, (self.status, self.segment, self.reason)


def solver(nlp: Nlp, settings: IpoptSettings = DEFAULT_SETTINGS) -> ca.Function:
    """The Ipopt instance of ``nlp`` for ``settings`` (built once, then kept on the NLP)."""
    key = settings.key()
    if key not in nlp.solvers:
        nlp.solvers[key] = ca.nlpsol("segments", "ipopt", nlp.problem,
                                     settings.for_segments(nlp.shape.segments,
                                                           nlp.knots))
    return nlp.solvers[key]


@dataclass(frozen=True)
class Bounds:
    """Everything that bounds one solve: the window's values, the limits, the area, and the
    objective's weights."""

    window: Window
    limits: Limits
    area: Box
    vessel: Vessel
    weights: Weights


def solve(nlp: Nlp, bounds: Bounds, guesses: Sequence[Array], label: int,
          settings: IpoptSettings = DEFAULT_SETTINGS,
          give_up_on: tuple[str, ...] = ()) -> tuple[Array, SegmentSolution]:
    """Solve from each guess in turn until one converges; a status in ``give_up_on`` or
    running out of time ends the attempts at once (another guess cannot cure it). Raises
    :class:`SolveFailed` naming Ipopt's status and the most violated constraint group."""
    b = bounds
    lbx, ubx = nlp.layout.bounds(b.window, b.limits, b.vessel, MIN_SEGMENT_TIME)
    lbg, ubg = nlp.constraint_bounds(b.window, b.limits, b.area)
    ipopt = solver(nlp, settings)
    params = nlp.parameters(b.window, b.weights)
    started = time.perf_counter()
    iterations, status, last, tried = 0, "not run", None, 0
    for attempt, z0 in enumerate(guesses, start=1):
        tried = attempt
        z0 = np.clip(z0, lbx, ubx)
        sol = ipopt(x0=z0, p=params, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        stats = ipopt.stats()
        status = stats.get("return_status", "unknown")
        iterations += int(stats.get("iter_count", 0))
        z = np.asarray(sol["x"]).ravel()
        last = (z, np.asarray(sol["g"]).ravel())
        if status in _CONVERGED:
            return z, SegmentSolution(label, Status.OK, status, iterations,
                                      time.perf_counter() - started, attempt,
                                      float(sol["f"]) * b.weights.scale)
        if status in give_up_on or status in _OUT_OF_TIME:
            break
    assert last is not None, "solve() needs at least one guess"
    z, g = last
    worst = nlp.worst_violation(z, g, lbx, ubx, lbg, ubg)
    raise SolveFailed(
        Status.INFEASIBLE, label,
        f"Ipopt ended with {status} after {tried} initial guess{'es' if tried > 1 else ''} "
        f"and {iterations} iterations; the most violated constraint group is "
        f"{worst.describe()}")

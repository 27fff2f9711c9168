"""Forward simulation of a planned segment: the same equations as the optimiser, a different
discretisation. The independent check of the trapezoid rule's accuracy, used by the
verification (:mod:`asvtraj.check.verify`) and by the back-end's mesh refinement
(:func:`asvtraj.backend.strategies.refine`)."""

from __future__ import annotations

import math
from collections.abc import Callable

import casadi as ca
import numpy as np

from asvtraj.backend.dynamics import Hydro, state_derivative
from asvtraj.backend.trajectory import SegmentTrajectory

Simulate = Callable[[SegmentTrajectory], tuple[float, np.ndarray]]


def simulator(hydro: Hydro, model: str,
              environment: tuple[float, float, float, float] | None = None,
              rtol: float = 1e-9, atol: float = 1e-10) -> Simulate:
    """A function that integrates a segment from its first knot under its thrust spline and
    returns the largest position gap at the knots (m) and the simulated states there
    ((n, 6)); ``inf`` and the first state when the integrator fails.

    The thrust is linear within an interval and kinks at knots, so each interval is
    integrated on its own (the state carried across, CasADi's ``mapaccum``): the integrator
    then never steps over a kink. It is SUNDIALS' CVODES, the variable-order Adams method
    for the boat's non-stiff dynamics, in C: a plan's every segment in milliseconds, where
    scipy's RK45 with a Python right-hand side took seconds on a harbour. The tolerances keep
    the integrator's own error near 1e-8 m, far below any drift worth reporting
    (millimetres). The right-hand side is :func:`~asvtraj.backend.dynamics.state_derivative`,
    the very expressions the optimiser differentiates, in the ``environment`` (current, wind)
    the plan was made for; made once, it serves every segment of a trajectory."""
    x, s = ca.SX.sym("x", 6), ca.SX.sym("s")
    p = ca.SX.sym("p", 5)  # the interval's length, its first and its last knot's thrusts
    thrust = p[1:3] + (p[3:5] - p[1:3]) * s  # s in [0, 1] across the interval
    xdot = ca.vertcat(*state_derivative(hydro, model, [x[i] for i in range(6)],
                                        [thrust[0], thrust[1]], environment))
    step = ca.integrator("interval", "cvodes", {"x": x, "p": p, "t": s, "ode": p[0] * xdot},
                         0.0, 1.0, {"abstol": atol, "reltol": rtol,
                                    "linear_multistep_method": "adams",
                                    "nonlinear_solver_iteration": "functional"})
    chains: dict[int, ca.Function] = {}  # intervals -> the integrator chained that often

    def simulate(segment: SegmentTrajectory) -> tuple[float, np.ndarray]:
        t, F, X = segment.t, segment.F, segment.x  # noqa: N806
        n = len(t) - 1
        if n not in chains:
            chains[n] = step.mapaccum("intervals", n)
        try:
            ends = chains[n](x0=X[0], p=np.vstack([np.diff(t), F[:-1].T, F[1:].T]))["xf"]
        except RuntimeError:  # the integrator gave up: no trustworthy state past the start
            return math.inf, X[:1].copy()
        sim = np.vstack([X[0], np.array(ends).T])
        return float(np.max(np.hypot(*(sim[:, :2] - X[:, :2]).T))), sim

    return simulate


def forward_drift(segment: SegmentTrajectory, hydro: Hydro, model: str,
                  environment: tuple[float, float, float, float] | None = None,
                  rtol: float = 1e-9, atol: float = 1e-10) -> tuple[float, np.ndarray]:
    """One segment's drift and simulated states (:func:`simulator`; for a whole trajectory
    make the simulator once)."""
    return simulator(hydro, model, environment, rtol, atol)(segment)

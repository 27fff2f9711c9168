"""Forward simulation of a planned segment: the same equations as the optimiser, a different
discretisation. The independent check of the trapezoid rule's accuracy, used by the
verification (:mod:`asvtraj.check.verify`) and by the back-end's mesh refinement
(:func:`asvtraj.backend.strategies.refine`)."""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from asvtraj.backend.dynamics import Hydro, state_derivative
from asvtraj.backend.trajectory import SegmentTrajectory


def forward_drift(segment: SegmentTrajectory, hydro: Hydro, model: str,
                  environment: tuple[float, float, float, float] | None = None,
                  rtol: float = 1e-9, atol: float = 1e-10) -> tuple[float, np.ndarray]:
    """Integrate the segment from its first knot under its thrust spline; return the largest
    position gap at the knots (m) and the simulated states there ((n, 6)).

    The thrust is linear within an interval and kinks at knots, so each interval is
    integrated on its own (the state carried across): RK45 then takes long steps instead of
    stumbling over the kinks. The tolerances keep the integrator's own error near 1e-8 m, far
    below any drift worth reporting (millimetres). The right-hand side is
    :func:`~asvtraj.backend.dynamics.state_derivative` on floats, the very expressions the optimiser
    differentiates, in the ``environment`` (current, wind) the plan was made for."""
    t, F = segment.t, segment.F  # noqa: N806
    sim = np.empty_like(segment.x)
    sim[0] = segment.x[0]
    for k in range(len(t) - 1):
        t0, f0, slope = t[k], F[k], (F[k + 1] - F[k]) / (t[k + 1] - t[k])

        def rhs(time: float, x: np.ndarray, t0=t0, f0=f0, slope=slope) -> list[float]:
            thrust = f0 + slope * (time - t0)
            return list(state_derivative(hydro, model, x.tolist(), thrust.tolist(),
                                         environment))

        sol = solve_ivp(rhs, (t[k], t[k + 1]), sim[k], method="RK45", rtol=rtol, atol=atol)
        if not sol.success:
            return math.inf, sim[:k + 1]
        sim[k + 1] = sol.y[:, -1]
    return float(np.max(np.hypot(*(sim[:, :2] - segment.x[:, :2]).T))), sim

"""Trapezoidal direct collocation: how the segments become one NLP (Betts 2010, Sec. 4.6;
Kelly 2017). The problem itself is :mod:`asvtraj.backend.problem`; solving is
:mod:`asvtraj.backend.solve`.

Terms: a *segment* has N *intervals* and N + 1 *knots*; consecutive segments of one NLP share
their junction knot, so states, thrusts and therefore accelerations (nu_dot = f(x, F)) are
continuous across junctions, as the paper requires (the paper keeps nu_dot as extra state; we
compute it from the dynamics at each knot, which is equivalent and keeps the NLP small).

**The layout** (:class:`~asvtraj.backend.layout.Layout`): the decision vector is
z = [X, F, T], the state x_k = [x y psi u v r] and the thrusts F_k = [F1 F2] at every knot
(knot by knot) and the segment times t_i in (0, T], each divided by its scale so that Ipopt
sees numbers near one. The parameters p are named blocks
(:class:`~asvtraj.backend.layout.ParameterLayout`): the objective's weights
(:func:`asvtraj.backend.costs.weight_parameters`), the current and wind (with an environment),
then what each constraint family declares.

**The constraints** are the families of :mod:`asvtraj.backend.families`, in the order of
their list, each returning named rows with their bounds, so that the row order is written
once and a failed solve is diagnosed by iterating the same groups; **the objective** is the
sum of the terms of :mod:`asvtraj.backend.costs`.

Everything that changes between segments and runs enters through the variables' bounds and
the parameters, so one NLP is built per *shape* (hydrodynamics, model, objective, N, number
of segments, ...) and reused for every segment and run in the process.
"""

from __future__ import annotations

import time
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.costs import Knots, total_cost, weight_parameters
from asvtraj.backend.dynamics import dynamics_function
from asvtraj.backend.families import CONSTRAINT_FAMILIES
from asvtraj.backend.layout import (
    ConstraintFamily,
    ConstraintGroup,
    Layout,
    Nlp,
    Parameter,
    ParameterLayout,
    Shape,
)
from asvtraj.backend.trajectory import SegmentTrajectory
from asvtraj.backend.transcript import Transcript

Array = NDArray[np.float64]


def parameter_layout(shape: Shape) -> ParameterLayout:
    """The NLP's named parameters: the objective's weights, the environment's four numbers
    (current east, north in m/s, wind east, north in N), then each family's."""
    blocks = list(weight_parameters(shape.formulation))
    if shape.environment:
        blocks.append(Parameter("environment", 4, lambda window, weights: list(
            window.environment or (0.0, 0.0, 0.0, 0.0))))
    families: tuple[ConstraintFamily, ...] = (*CONSTRAINT_FAMILIES, *shape.extra_constraints)
    for family in families:
        blocks += family.parameters(shape)
    names = [b.name for b in blocks]
    if len(set(names)) != len(names):
        raise ValueError(f"two parameters share a name: {names}")
    return ParameterLayout(tuple(blocks))


@lru_cache(maxsize=32)
def transcribe(shape: Shape, x_scale: tuple[float, ...], f_scale: tuple[float, ...],
               t_scale: float) -> Nlp:
    """Transcribe one problem shape (memoised: pure in its arguments)."""
    started = time.perf_counter()
    S = shape.segments  # noqa: N806
    layout = Layout(shape.intervals, np.array(x_scale), np.array(f_scale), t_scale,
                    bool(shape.traffic))
    K, first = layout.knots, layout.offsets  # noqa: N806
    xs, fs = layout.x_scale, layout.f_scale
    Z = ca.SX.sym("z", 8 * K + S + (S - 1 if layout.clocks else 0))  # noqa: N806
    # States and thrusts as (6, K) and (2, K) matrices, one column per knot: every row group
    # is one matrix expression over all knots (one call into CasADi, not one per knot).
    X = ca.reshape(Z[:6 * K], 6, K) * ca.repmat(ca.DM(xs), 1, K)  # noqa: N806
    F = ca.reshape(Z[6 * K:8 * K], 2, K) * ca.repmat(ca.DM(fs), 1, K)  # noqa: N806
    T = Z[8 * K:8 * K + S] * t_scale  # noqa: N806
    C = Z[8 * K + S:] * layout.clock_scale  # noqa: N806  (each segment's start, after the first)
    parameters = parameter_layout(shape)
    params = ca.SX.sym("p", parameters.size)
    p = parameters.of(params)
    dyn = dynamics_function(shape.hydro, shape.model, shape.environment)
    env = [ca.repmat(p["environment"], 1, K)] if shape.environment else []
    xdot, nu_dot, tau = dyn.map(K)(X, F, *env)
    nlp = Transcript(shape, layout, X, F, T, C, xdot, nu_dot, tau, p)

    g: list[ca.SX] = []
    groups: list[ConstraintGroup] = []
    families: tuple[ConstraintFamily, ...] = (*CONSTRAINT_FAMILIES, *shape.extra_constraints)
    for family in families:
        for rows in family.rows(nlp):
            start = sum(int(r.numel()) for r in g)
            g.append(ca.vec(rows.rows))
            groups.append(ConstraintGroup(rows.name, start, start + int(rows.rows.numel()),
                                          rows.per, rows.bounds, rows.knots))

    segments = [Knots.of(X[:, ks], F[:, ks], tau[:, ks], nu_dot[:, ks], T[s])
                for s in range(S) for ks in [slice(first[s], first[s + 1] + 1)]]
    cost = total_cost(segments, p, shape.formulation, shape.objective)
    problem = {"x": Z, "p": params, "f": cost, "g": ca.vertcat(*g)}
    functions = ca.Function("nlp_fg", [Z, params], [cost, problem["g"]], ["z", "p"],
                            ["f", "g"])
    return Nlp(shape=shape, layout=layout, problem=problem, functions=functions,
               groups=tuple(groups), parameter_layout=parameters,
               build_s=time.perf_counter() - started)


def segment_trajectories(nlp: Nlp, z: Array, t0: float,
                         environment: tuple[float, ...] | None = None) -> list[SegmentTrajectory]:
    """The NLP's answer ``z`` as one :class:`SegmentTrajectory` per segment, from time
    ``t0`` (in ``environment``, when the NLP has one)."""
    X, F, T = nlp.unpack(z)  # noqa: N806
    dyn = dynamics_function(nlp.shape.hydro, nlp.shape.model, nlp.shape.environment)
    env = [np.tile(np.asarray(environment or (0.0,) * 4, float).reshape(4, 1), (1, 1))] \
        if nlp.shape.environment else []
    out = []
    for s, duration in enumerate(T):
        ks = nlp.layout.segment_knots(s)
        xs, fs = X[ks], F[ks]
        xdot, _, tau = dyn(xs.T, fs.T, *[np.tile(e, (1, xs.shape[0])) for e in env])
        out.append(SegmentTrajectory(
            t=t0 + np.linspace(0.0, duration, nlp.shape.intervals[s] + 1), x=xs.copy(),
            F=fs.copy(), xdot=np.asarray(xdot).T, tau=np.asarray(tau).T))
        t0 += float(duration)
    return out

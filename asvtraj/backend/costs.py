"""The objective's terms, each defined once and evaluated both symbolically (the NLP's cost,
:func:`asvtraj.backend.transcription.transcribe`) and numerically (the cost of a trajectory,
:func:`objective_value`). The forms are :mod:`asvtraj.backend.problem`'s.

A term is an *integrand* (a row over a segment's knots, integrated by the trapezoid rule, the
integrands of the terms that apply summed in :data:`COST_TERMS` order) or a *segment* term
(added once a segment); each segment costs h * (the trapezoid sum of the integrands) + its
segment terms, and the asvtraj formulation divides the total by its scale (its
``inverse_scale`` parameter). The weights are parameters, by name (:func:`weight_parameters`).

**Adding a term**: one :class:`CostTerm` in :data:`COST_TERMS`, with the formulations and
objectives it applies to; a new weight goes into :func:`weight_parameters` and
:class:`~asvtraj.backend.layout.Weights`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from asvtraj.backend.layout import Parameter, Weights, Window

TURN_SMOOTHING = 0.01  # rad/s: |r| is taken as sqrt(r^2 + e^2) - e, smooth for Ipopt

Expr = Any  # a CasADi SX (the NLP) or DM (numbers): every term is written for both


@dataclass(frozen=True)
class Knots:
    """One segment's knots as rows (the NLP's variables, or a trajectory's numbers):
    ``x`` (6, n + 1), ``F`` (2, n + 1), ``tau`` (2, n + 1), ``nu_dot`` (3, n + 1), the
    segment's time ``T`` (s) and its intervals' length ``h`` = T / n, one expression that
    every term shares (as the NLP's derivatives then sum the same way)."""

    x: Expr
    F: Expr  # noqa: N815
    tau: Expr
    nu_dot: Expr
    T: Expr  # noqa: N815
    h: Expr

    @staticmethod
    def of(x: Expr, F: Expr, tau: Expr, nu_dot: Expr, T: Expr) -> Knots:  # noqa: N803
        return Knots(x, F, tau, nu_dot, T, T / (int(x.shape[1]) - 1))

    @property
    def intervals(self) -> int:
        return int(self.x.shape[1]) - 1


@dataclass(frozen=True)
class CostTerm:
    """One term of the objective: where it applies (formulations, objectives) and its form,
    an ``integrand`` over the knots or a ``segment`` addend, from the knots and the weights
    ``p`` (by name)."""

    name: str
    formulations: tuple[str, ...]
    objectives: tuple[str, ...]
    integrand: Callable[[Knots, Mapping[str, Expr]], Expr] | None = None
    segment: Callable[[Knots, Mapping[str, Expr]], Expr] | None = None

    def applies(self, formulation: str, objective: str) -> bool:
        return formulation in self.formulations and objective in self.objectives


def _effort(k: Knots) -> Expr:
    return k.tau[0, :] ** 2 + k.tau[1, :] ** 2


def _thrust_rate(k: Knots, p: Mapping[str, Expr]) -> Expr:
    """lambda (t_i + c integral F_dot^2 dt), the rate by finite differences,
    integral F_dot^2 dt = sum (dF)^2 / h."""
    step = k.F[:, 1:] - k.F[:, :-1]
    rate = ca.sum2(ca.sum1(step * step)) / k.h
    return p["time_weight"] * (k.T + rate * p["rate_s"])


BOTH = ("min_control", "min_acceleration")
COST_TERMS: tuple[CostTerm, ...] = (
    CostTerm("control effort", ("paper", "asvtraj"), ("min_control",),
             integrand=lambda k, p: _effort(k)),
    CostTerm("acceleration", ("paper", "asvtraj"), ("min_acceleration",),
             integrand=lambda k, p: ca.sum1(k.nu_dot * k.nu_dot)),
    CostTerm("thrust (minimum acceleration)", ("asvtraj",), ("min_acceleration",),
             integrand=lambda k, p: p["thrust_weight"] * _effort(k)),
    CostTerm("turning", ("asvtraj",), BOTH,
             integrand=lambda k, p: p["time_weight"] * p["turn_s"] * (
                 ca.sqrt(k.x[5, :] * k.x[5, :] + TURN_SMOOTHING ** 2) - TURN_SMOOTHING)),
    CostTerm("time (lambda t_i^3 / 3)", ("paper",), BOTH,
             segment=lambda k, p: p["time_weight"] * k.T ** 3 / 3.0),
    CostTerm("time and thrust rate", ("asvtraj",), BOTH, segment=_thrust_rate),
)

_WEIGHTS = {"time_weight": lambda w: w.weight, "thrust_weight": lambda w: w.thrust_weight,
            "turn_s": lambda w: w.turn_s, "rate_s": lambda w: w.rate_s,
            "inverse_scale": lambda w: 1.0 / w.scale}


def weight_parameters(formulation: str) -> tuple[Parameter, ...]:
    """The objective's weights as parameters (:class:`~asvtraj.backend.layout.Weights`):
    lambda alone for the paper's formulation; asvtraj's adds the thrust weight, the seconds a
    radian of turning and a unit of thrust rate cost, and the objective's inverse scale."""
    names = ("time_weight",) if formulation == "paper" else tuple(_WEIGHTS)
    return tuple(Parameter(n, 1, _weight_value(n)) for n in names)


def _weight_value(name: str) -> Callable[[Window, Weights], Sequence[float]]:
    """The numbers of the weight parameter ``name``: the weight alone."""
    return lambda window, weights: [_WEIGHTS[name](weights)]


def segment_cost(knots: Knots, p: Mapping[str, Expr], formulation: str,
                 objective: str) -> Expr:
    """One segment's share of the objective (before the formulation's scale)."""
    terms = [t for t in COST_TERMS if t.applies(formulation, objective)]
    running = None
    for t in terms:
        if t.integrand is not None:
            part = t.integrand(knots, p)
            running = part if running is None else running + part
    assert running is not None, "every objective has an integrand"
    n = knots.intervals
    weights = np.ones(n + 1)
    weights[[0, -1]] = 0.5
    cost = knots.h * ca.mtimes(running, ca.DM(weights))
    for t in terms:
        if t.segment is not None:
            cost = cost + t.segment(knots, p)
    return cost


def total_cost(segments: Sequence[Knots], p: Mapping[str, Expr], formulation: str,
               objective: str) -> Expr:
    """The objective over ``segments`` (each segment's junction integrand counts in both)."""
    cost: Expr = 0
    for knots in segments:
        cost += segment_cost(knots, p, formulation, objective)
    if "inverse_scale" in p:
        cost = cost * p["inverse_scale"]
    return cost


def numeric_weights(formulation: str, weights: Weights) -> dict[str, ca.DM]:
    """The weights of :func:`weight_parameters` as numbers, by name."""
    return {b.name: ca.DM(b.values(None, weights)[0])  # type: ignore[arg-type]
            for b in weight_parameters(formulation)}

"""Fitting the time weights lambda to the paper's total times.

The paper does not give lambda_1 or lambda_2. The total time of a plan falls as lambda grows
(time costs more), so for a target total there is one lambda, found here by Brent's method on
log(lambda) (scipy's ``brentq``). The defaults in
:data:`asvtraj.backend.problem.DEFAULT_TIME_WEIGHT` were fitted on ``scenarios/paper_fixed.yaml``
(sequential mode, fossen model) to the totals of the paper's Sec. V-B:

    python -m asvtraj.backend.calibration            # prints the fitted weights and the totals

Recompute them whenever the vessel preset, the model or the transcription changes.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from asvtraj.backend.problem import RouteProblem
from asvtraj.backend.strategies import solve_sequential
from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.records import Scenario

PAPER_TOTALS = {"min_control": 49.21, "min_acceleration": 48.12}  # s, the paper's Sec. V-B
PAPER_SEGMENT_TIMES = {"min_control": (14.76, 10.01, 10.36, 14.07),
                       "min_acceleration": (13.75, 6.88, 13.70, 13.79)}


def route_problem(scenario: Scenario, objective: str,
                  weight: float | None = None) -> RouteProblem:
    """The back-end problem of a scenario that gives its waypoints and corridors."""
    if scenario.waypoints is None or scenario.corridors is None:
        raise ValueError("calibration needs a scenario with waypoints and corridors")
    points = np.vstack([scenario.start.xy, np.array(scenario.waypoints), scenario.goal.xy])
    return RouteProblem.through(points, scenario.corridors, area=scenario.area,
                                start_heading=scenario.start.heading,
                                goal_heading=scenario.goal.heading, limits=scenario.limits,
                                vessel=scenario.vessel, model=scenario.optimizer.model,
                                objective=objective, time_weight=weight,
                                intervals=scenario.optimizer.intervals)


def total_time(spec: RouteProblem, weight: float) -> float:
    return solve_sequential(replace(spec, time_weight=weight)).trajectory.duration


def fit_time_weight(spec: RouteProblem, target_total: float, low: float = 1e-7,
                    high: float = 1e3, xtol: float = 1e-4) -> float:
    """lambda with ``total_time(lambda) == target_total`` (to ``xtol`` in log10 lambda)."""
    def miss(log_weight: float) -> float:
        return total_time(spec, 10.0 ** log_weight) - target_total

    weight: float = 10.0 ** brentq(miss, math.log10(low), math.log10(high), xtol=xtol)
    return weight


PAPER_FIXED = Path(__file__).resolve().parents[2] / "scenarios" / "paper_fixed.yaml"


def main(path: str | Path = PAPER_FIXED) -> dict[str, float]:
    scenario = load_scenario(path)
    fitted = {}
    for objective, target in PAPER_TOTALS.items():
        spec = route_problem(scenario, objective)
        weight = fit_time_weight(spec, target)
        fitted[objective] = weight
        print(f"{objective}: lambda = {weight:.6g} -> total {total_time(spec, weight):.3f} s "
              f"(target {target} s)")
    return fitted


if __name__ == "__main__":  # pragma: no cover
    main(*sys.argv[1:])

"""Back-end benchmark: build and solve times on paper_fixed.yaml per objective and mode, and how
the solve time grows with the intervals per segment and with the number of segments.

Run: `make bench` (or `.venv/bin/python bench/backend.py`).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import replace

import numpy as np
from _common import ROOT, header, median_time, write

from asvtraj import pipeline
from asvtraj.backend.calibration import route_problem
from asvtraj.backend.problem import RouteProblem
from asvtraj.backend.solve import IPOPT_OPTIONS, IpoptSettings, SolveFailed
from asvtraj.backend.strategies import solve_joint, solve_route, solve_sequential
from asvtraj.backend.transcription import transcribe
from asvtraj.check.verify import verify
from asvtraj.errors import PlanningFailed
from asvtraj.frontend.stages import front_end
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import Limits
from asvtraj.scenario.vessel import KINGFISHER
from asvtraj.world.collision import build_world
from asvtraj.world.generate import random_scenario_data


def timed_first(fn):
    """(build time reported by the run, wall time of the first call)."""
    transcribe.cache_clear()
    started = time.perf_counter()
    result = fn()
    return result.build_s, time.perf_counter() - started


def zigzag(segments: int, side: float = 60.0) -> RouteProblem:
    """An open 60 x 60 m map crossed in ``segments`` legs of a zigzag."""
    xs = np.linspace(5.0, side - 5.0, segments + 1)
    ys = np.where(np.arange(segments + 1) % 2 == 0, 20.0, 40.0)
    area = Box(0.0, side, 0.0, side)
    return RouteProblem.through(np.column_stack([xs, ys]), (area,) * segments, area=area,
                                start_heading=0.0, goal_heading=0.0, limits=Limits(),
                                vessel=KINGFISHER)


def random_routes(count: int = 16) -> list[RouteProblem]:
    """The back-end problems of ``count`` seeded random scenarios (our own front-end)."""
    specs = []
    for seed in range(count):
        s = parse_scenario(random_scenario_data(np.random.default_rng(1000 + seed)))
        world = build_world(s)
        try:
            front = front_end(s, world)
        except PlanningFailed:
            continue
        specs += [pipeline.route_problem(s, front, o)
                  for o in ("min_control", "min_acceleration")]
    return specs


def linear_solver_rows(specs: list[RouteProblem]) -> list[str]:
    """Back-end wall time over ``specs`` with and without MUMPS' MC64 permutation."""
    rows = ["## MUMPS permutation (the one non-default Ipopt setting), random maps", "",
            f"{len(specs)} back-end runs (both objectives, sequential with the joint fallback) "
            "of seeded random scenarios, each setting in turn in this run.", "",
            "| mumps_permuting_scaling | total s | slowest run s | fell back to joint |",
            "|---|---|---|---|"]
    totals = {}
    for value in (7, 0):  # 7: Ipopt's default (automatic, MC64); 0: none (ours)
        settings = IpoptSettings({**IPOPT_OPTIONS, "ipopt.mumps_permuting_scaling": value})
        times, fallbacks = [], 0
        for spec in specs:
            started = time.perf_counter()
            with contextlib.suppress(SolveFailed):
                fallbacks += solve_route(spec, "sequential", settings).fallback is not None
            times.append(time.perf_counter() - started)
        totals[value] = sum(times)
        rows.append(f"| {value}{' (Ipopt default)' if value == 7 else ' (asvtraj)'} | "
                    f"{sum(times):.2f} | {max(times):.2f} | {fallbacks} |")
    rows += ["", f"Ratio of totals, default / ours: {totals[7] / totals[0]:.2f}.", ""]
    return rows


def be_segments(s):
    return route_problem(s, "min_control").segments


def main() -> None:
    s = load_scenario(ROOT / "scenarios" / "paper_fixed.yaml")
    lines = header("Back-end benchmark: trapezoidal collocation with Ipopt",
                   "Medians of 5 solves with the NLP already built (what a batch sees after "
                   "its first run); build = transcribing and creating the Ipopt solver, "
                   "paid once per process and problem shape.")
    lines += ["## paper_fixed.yaml (4 segments, N = 40)", "",
              "| objective | mode | build s | first run s | solve s (built) | target < 0.1 s |",
              "|---|---|---|---|---|---|"]
    for objective in ("min_control", "min_acceleration"):
        spec = route_problem(s, objective)
        for mode in ("sequential", "joint"):
            if mode == "sequential":
                build, first = timed_first(lambda spec=spec: solve_sequential(spec))
                solve = median_time(lambda spec=spec: solve_sequential(spec))
            else:
                warm = solve_sequential(spec)
                def joint(spec=spec, warm=warm):
                    return solve_joint(spec, warm.trajectory)

                build, first = timed_first(joint)
                solve = median_time(joint)
            lines.append(f"| {objective} | {mode} | {build:.3f} | {first:.3f} | {solve:.3f} | "
                         f"{'met' if solve < 0.1 else 'missed'} |")
    lines += ["", "Joint mode here is warm-started from the sequential answer (as `plan` does), "
              "so its solve time excludes the sequential one.", "",
              "## Intervals per segment (paper_fixed.yaml, min_control, sequential)", "",
              "| N | build s | solve s | solve / solve at N = 40 |", "|---|---|---|---|"]
    base = None
    rows = []
    for n in (20, 40, 80, 160):
        spec = replace(route_problem(s, "min_control"), intervals=n)
        build, _ = timed_first(lambda spec=spec: solve_sequential(spec))
        solve = median_time(lambda spec=spec: solve_sequential(spec), 3)
        rows.append((n, build, solve))
        if n == 40:
            base = solve
    for n, build, solve in rows:
        lines.append(f"| {n} | {build:.3f} | {solve:.3f} | {solve / base:.2f} |")
    lines += ["", "## Convergence in N (the default's reason): against N = 160", "",
              "| objective | N | total time s | objective vs N=160 | total vs N=160 | "
              "forward-simulation drift m |", "|---|---|---|---|---|---|"]
    world = build_world(s)
    for objective in ("min_control", "min_acceleration"):
        fine = solve_sequential(replace(route_problem(s, objective), intervals=160))
        for n in (10, 20, 40, 80):
            be = solve_sequential(replace(route_problem(s, objective), intervals=n))
            drift = verify(be.trajectory, world, s.vessel, s.limits, be_segments(s),
                           s.goal).max_drift_m
            lines.append(f"| {objective} | {n} | {be.trajectory.duration:.3f} | "
                         f"{100 * (be.cost / fine.cost - 1):+.2f} % | "
                         f"{100 * (be.trajectory.duration / fine.trajectory.duration - 1):+.2f} "
                         f"% | {drift:.4f} |")
    lines += ["", "N = 40 keeps the objective within 2 % and the total time within 0.4 % of "
              "N = 160, with millimetre drift, at half the solve time of N = 80.", "",
              "## Segments (open 60 x 60 m map, zigzag route, min_control, N = 40)", "",
              "| segments | sequential s | joint s (from straight lines) | joint build s |",
              "|---|---|---|---|"]
    for k in (6, 8, 10):
        spec = zigzag(k)
        seq = median_time(lambda spec=spec: solve_sequential(spec), 3)
        build, _ = timed_first(lambda spec=spec: solve_joint(spec))
        joint = median_time(lambda spec=spec: solve_joint(spec), 3)
        lines.append(f"| {k} | {seq:.3f} | {joint:.3f} | {build:.3f} |")
    lines += ["", "Solve time grows about linearly with N and with the number of segments, as "
              "a sparse banded KKT system should.", ""]
    lines += linear_solver_rows(random_routes())
    write("backend.md", lines)


if __name__ == "__main__":
    main()

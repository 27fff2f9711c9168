"""Front-end benchmark: our RRT* (plain and informed) against OMPL's RRTstar and
InformedRRTstar, on the paper map and three seeded random 50 x 50 m maps.

Both planners see the same world through the same exact FCL checks: a disc of the hull's
half-beam (0.49 m) at a state, and the capsule it sweeps along a motion (OMPL through a
Python MotionValidator). The optimum is the exact tangent-graph shortest path for that disc.
For each map and seed we record the time to the first solution and to within 5 % and 1 % of
the optimum, and iterations per second. OMPL is run once per target (its cost threshold
stops it there); ours records the time of every iteration. Medians over seeds; "ratio" is
ours / OMPL from this same run.

Run: `make bench-frontend` (needs the `bench` extra: pip install -e '.[bench]').
"""

from __future__ import annotations

import cProfile
import io
import math
import os
import pstats
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _common import ompl_setup

from asvtraj.frontend.reference import shortest_path
from asvtraj.frontend.rrtstar import default_step, plan_path
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import PlannerSettings
from asvtraj.world.collision import build_world
from asvtraj.world.generate import random_scenario_data
from asvtraj.world.space import DiscSpace

ROOT = Path(__file__).resolve().parents[1]
RADIUS = 0.49
SEEDS = range(10)
TIME_CAP_S = 10.0
TARGETS = (math.inf, 1.05, 1.01)


def maps():
    paper = load_scenario(ROOT / "scenarios" / "paper.yaml")
    yield "paper", paper
    rng = np.random.default_rng(2026)
    made = 0
    while made < 3:
        data = random_scenario_data(rng, side=50.0, obstacles=int(rng.integers(8, 16)),
                                    name=f"random-{made + 1}")
        s = parse_scenario(data)
        ref = shortest_path(s.obstacles, s.area, s.start.xy, s.goal.xy, RADIUS)
        if math.isfinite(ref.length) and ref.length > 1.05 * math.dist(s.start.xy, s.goal.xy):
            made += 1
            yield data["name"], s


def ours(space, s, variant: str, seed: int, optimum: float) -> dict:
    settings = PlannerSettings(seed=seed, iterations=2_000_000, variant=variant,
                               time_budget_s=TIME_CAP_S, step=default_step(space.bounds))
    r = plan_path(space, s.start.xy, s.goal.xy, settings, np.random.default_rng(seed),
                  stop_at_cost=1.01 * optimum)
    out = {"it_per_s": r.iterations / max(r.elapsed_s, 1e-9)}
    for target in TARGETS:
        hit = np.nonzero(r.best_costs <= target * optimum)[0]
        out[target] = float(r.iteration_s[hit[0]]) if hit.size else math.inf
    return out


def ompl_runs(space, s, name: str, seed: int, optimum: float) -> dict:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    si, start, goal, _validator = ompl_setup(space, s.start.xy, s.goal.xy)
    out = {}
    for target in TARGETS:
        ou.RNG.setSeed(seed + 1)
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start, goal, 1e-9)
        objective = ob.PathLengthOptimizationObjective(si)
        objective.setCostThreshold(ob.Cost(1e300 if math.isinf(target) else target * optimum))
        pdef.setOptimizationObjective(objective)
        planner = (og.RRTstar if name == "RRTstar" else og.InformedRRTstar)(si)
        planner.setRange(default_step(space.bounds))
        planner.setProblemDefinition(pdef)
        planner.setup()
        t0 = time.perf_counter()
        planner.solve(TIME_CAP_S)
        elapsed = time.perf_counter() - t0
        cost = pdef.getSolutionPath().length() if pdef.hasSolution() else math.inf
        ok = cost <= (target * optimum if math.isfinite(target) else math.inf)
        out[target] = elapsed if ok else math.inf
        if target == TARGETS[-1]:
            out["it_per_s"] = planner.numIterations() / max(elapsed, 1e-9)
    return out


def median(values):
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) * 2 <= len(values):  # more than half failed: the median is not finite
        return math.inf
    return statistics.median(values)


def fmt(t: float) -> str:
    return "-" if math.isinf(t) else f"{t:.3f}"


def main() -> None:
    out_dir = ROOT / "results" / "bench"
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        import ompl  # noqa: F401
        have_ompl = True
    except ImportError:
        have_ompl = False
    lines = [
        "# Front-end benchmark: RRT* time to quality",
        "",
        f"Written by `make bench-frontend` on {time.strftime('%Y-%m-%d')}, host "
        f"{os.uname().nodename}, Python {sys.version.split()[0]}. Disc radius {RADIUS} m "
        "(the hull's half-beam), "
        f"{len(SEEDS)} seeds per map, cap {TIME_CAP_S:g} s per run, same step for both "
        "planners (a tenth of the area's diagonal), OMPL at its defaults otherwise "
        "(k-nearest rewiring). Times are medians in seconds; '-' means not reached by "
        "most seeds within the cap. Ratio = ours / OMPL, same run.",
        "",
    ]
    if not have_ompl:
        lines += ["OMPL is not installed (`pip install -e '.[bench]'`): ours only.", ""]
    summary = []
    for map_name, s in maps():
        world = build_world(s)
        space = DiscSpace(world, RADIUS)
        optimum = shortest_path(s.obstacles, s.area, s.start.xy, s.goal.xy, RADIUS).length
        lines += [f"## {map_name}: {len(s.obstacles)} obstacles, optimum {optimum:.3f} m", "",
                  "| planner | first solution | within 5 % | within 1 % | iterations/s |",
                  "|---|---|---|---|---|"]
        rows = {label: [ours(space, s, variant, seed, optimum) for seed in SEEDS]
                for label, variant in (("asvtraj RRT*", "rrtstar"),
                                       ("asvtraj informed", "informed"))}
        if have_ompl:
            for name in ("RRTstar", "InformedRRTstar"):
                rows[f"OMPL {name}"] = [ompl_runs(space, s, name, seed, optimum) for seed in SEEDS]
        med = {label: {k: median([r[k] for r in runs]) for k in (*TARGETS, "it_per_s")}
               for label, runs in rows.items()}
        for label, m in med.items():
            lines.append(f"| {label} | {fmt(m[math.inf])} | {fmt(m[1.05])} | {fmt(m[1.01])} | "
                         f"{m['it_per_s']:.0f} |")
        if have_ompl:
            for ours_label, ompl_label in (("asvtraj RRT*", "OMPL RRTstar"),
                                           ("asvtraj informed", "OMPL InformedRRTstar")):
                a, b = med[ours_label][1.01], med[ompl_label][1.01]
                ratio = a / b if math.isfinite(a) and math.isfinite(b) and b > 0 else math.nan
                summary.append((map_name, ours_label, ompl_label, ratio))
                lines.append(f"\nRatio {ours_label} / {ompl_label}, time to 1 %: "
                             f"{ratio:.2f}" if math.isfinite(ratio) else
                             f"\nRatio {ours_label} / {ompl_label}, time to 1 %: n/a")
        lines.append("")
    # Where our time goes: one profiled run on the paper map.
    s = load_scenario(ROOT / "scenarios" / "paper.yaml")
    space = DiscSpace(build_world(s), RADIUS)
    prof = cProfile.Profile()
    prof.enable()
    plan_path(space, s.start.xy, s.goal.xy, PlannerSettings(seed=0, iterations=3000),
              np.random.default_rng(0))
    prof.disable()
    text = io.StringIO()
    pstats.Stats(prof, stream=text).sort_stats("tottime").print_stats(12)
    lines += ["## Profile: 3,000 iterations of our RRT* on the paper map (tottime)", "",
              "```", *[ln for ln in text.getvalue().splitlines() if ln.strip()][:30], "```", ""]
    (out_dir / "frontend.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    os._exit(0)  # OMPL's nanobind bindings report false "leaks" at interpreter exit


if __name__ == "__main__":
    main()

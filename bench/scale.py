"""Scale benchmark: the front-end on large cluttered maps against OMPL, given the same time, and
what a collision query costs as the obstacles grow.

On seeded maps (asvtraj.world.generate.cluttered_scenario_data: 300 m with 150 obstacles, 600 m with
600, 1 km with 1,500; start and goal in opposite corners, 9 % of the water covered), at
default settings:

* our whole front-end (RRT*, route, corridor chains) and its route length;
* OMPL's RRTstar and InformedRRTstar (the `bench` extra) given that same wall time, on the
  same free space: the same disc (the planner's radius) through the same FCL checks, with
  the same longest edge; their raw path length, and after OMPL's own simplifier;
* the cost of one collision query (a disc swept along a move of the planner's step) against
  the obstacle count;
* `plan --objective both` end to end on the 600 m map.

Run: `make bench` (or `.venv/bin/python bench/scale.py`).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np
from _common import header, ompl_setup, write

from asvtraj.frontend.stages import front_end
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import parse_scenario
from asvtraj.world.collision import build_world
from asvtraj.world.generate import cluttered_scenario_data
from asvtraj.world.space import DiscSpace, edge_radius

MAPS = ((300.0, 150), (600.0, 600), (1000.0, 1500))
QUERIES = 4000


def scenario(side: float, count: int):
    data = cluttered_scenario_data(np.random.default_rng(int(side)), side, count,
                                   name=f"clutter-{int(side)}")
    return parse_scenario(data)


def ompl_length(space: DiscSpace, s, name: str, budget_s: float, step: float,
                seed: int = 1) -> tuple[float, float, float]:
    """OMPL planner ``name`` on ``space`` for ``budget_s``: (raw length, simplified length,
    simplifier time); inf when it found no path."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed)
    si, start, goal, _validator = ompl_setup(space, s.start.xy, s.goal.xy)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal, 1e-9)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    planner = (og.RRTstar if name == "RRTstar" else og.InformedRRTstar)(si)
    planner.setRange(step)
    planner.setProblemDefinition(pdef)
    planner.setup()
    planner.solve(budget_s)
    if not pdef.hasSolution():
        return math.inf, math.inf, 0.0
    path = pdef.getSolutionPath()
    raw = path.length()
    t0 = time.perf_counter()
    og.PathSimplifier(si).simplifyMax(path)
    return raw, path.length(), time.perf_counter() - t0


def query_cost(world, radius: float, step: float, rng: np.random.Generator) -> tuple[float, float]:
    """Microseconds and FCL calls per swept-disc query of length ``step``."""
    a = world.area
    starts = np.column_stack([rng.uniform(a.x_min, a.x_max, QUERIES),
                              rng.uniform(a.y_min, a.y_max, QUERIES)])
    angles = rng.uniform(-math.pi, math.pi, QUERIES)
    ends = starts + step * np.column_stack([np.cos(angles), np.sin(angles)])
    calls = world.queries
    t0 = time.perf_counter()
    for p, q in zip(starts, ends, strict=True):
        world.capsule_free(p, q, radius)
    elapsed = time.perf_counter() - t0
    return 1e6 * elapsed / QUERIES, (world.queries - calls) / QUERIES


def main() -> None:
    try:
        import ompl  # noqa: F401
        have_ompl = True
    except ImportError:
        have_ompl = False
    lines = header("Scale benchmark: the front-end on large cluttered maps",
                   "Default settings. OMPL (the `bench` extra) gets our whole front-end's wall "
                   "time, the same disc (our planner's radius), the same FCL checks and the "
                   "same longest edge.")
    lines += ["## Route length in the same time", "",
              "| map | obstacles | our front-end s | of it RRT* s | our route m | "
              "OMPL RRTstar m (simplified) | OMPL InformedRRTstar m (simplified) | "
              "ours / Informed |", "|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for side, count in MAPS:
        s = scenario(side, count)
        world = build_world(s)
        t0 = time.perf_counter()
        fe = front_end(s, world)
        ours_s = time.perf_counter() - t0
        length = float(np.linalg.norm(np.diff(fe.route, axis=0), axis=1).sum())
        # OMPL searches the very world ours did: obstacles grown by their margins.
        planning = fe.margins.world(world) if fe.margins is not None else world
        space = DiscSpace(planning, fe.route_radius, edge_radius(s.vessel, 0.0))
        cells = []
        informed = math.inf
        for name in ("RRTstar", "InformedRRTstar"):
            if not have_ompl:
                cells.append("-")
                continue
            raw, simple, _ = ompl_length(space, s, name, ours_s, fe.rrt.step)
            cells.append(f"{raw:.1f} ({simple:.1f})")
            if name == "InformedRRTstar":
                informed = raw
        ratio = length / informed if math.isfinite(informed) else math.nan
        verdicts.append(ratio)
        lines.append(f"| {int(side)} m | {count} | {ours_s:.1f} | {fe.rrt.elapsed_s:.1f} | "
                     f"{length:.1f} | {cells[0]} | {cells[1]} | {ratio:.3f} |")
    met = all(math.isfinite(r) and r <= 1.0 for r in verdicts)
    lines += ["", f"Goal: our route no longer than OMPL's InformedRRTstar given our time, on "
              f"every map: {'met' if met else 'missed'}.", ""]

    lines += ["## One collision query against the obstacle count", "",
              f"{QUERIES} random moves of the planner's step, a disc of the planner's radius "
              "swept along each (`World.capsule_free`).", "",
              "| map | obstacles | step m | us per query | FCL calls per query |",
              "|---|---|---|---|---|"]
    rng = np.random.default_rng(0)
    for side, count in ((150.0, 40), *MAPS, (1700.0, 5000)):
        s = scenario(side, count)
        world = build_world(s)
        us, calls = query_cost(world, 0.894, 30.0, rng)
        lines.append(f"| {int(side)} m | {count} | 30 | {us:.1f} | {calls:.2f} |")
    lines += ["", "The same move length on every map, so the cost shows what the obstacle count "
              "adds: one FCL call into the BVH of the exact footprints and one KD-tree lookup "
              "of the cylinders' centres, each of a cost that grows with the logarithm of the "
              "count (and with the obstacles a move actually reaches).", ""]

    s = scenario(600.0, 600)
    t0 = time.perf_counter()
    results = plan(s, ("min_control", "min_acceleration"), workers=None)
    wall = time.perf_counter() - t0
    lines += ["## `plan --objective both` on the 600 m map", "",
              "| objective | status | segments | front-end s | back-end s | verify s |",
              "|---|---|---|---|---|---|"]
    for r in results:
        t = r.timings
        lines.append(f"| {r.objective} | {r.status} | "
                     f"{len(r.back.trajectory.segments) if r.back else '-'} | "
                     f"{t['frontend_s']:.1f} | {t['backend_s']:.1f} | {t.get('verify_s', 0):.1f} |")
    lines += ["", f"Wall time, both objectives (solved on {min(2, os.cpu_count() or 1)} worker "
              f"processes): {wall:.1f} s. Goal: well under a minute: "
              f"{'met' if wall < 45.0 else 'missed'}.", ""]
    write("scale.md", lines)
    os._exit(0)  # OMPL's nanobind bindings report false "leaks" at interpreter exit


if __name__ == "__main__":
    main()

"""Front-end benchmark on maps that are mostly land: the RRT* sampling its rectangle (as before
issue 34) against sampling the free water with the channel bias and the channel's route
(``asvtraj.frontend.water``), on the same planner's space, seeds and caps, in one process.

Maps: a 2.5 km window of Kartverket's Trondheim chart round the Nidelva's mouth (from the end
of the canal to the harbour basin, and from the harbour down the river), a synthetic 6 m
channel zig-zagging through a 300 m square of land (tests/test_water.py), and
scenarios/helsinki.yaml (38 % free: above the threshold, it keeps the rectangle's samples; here
sampled both ways to show what the threshold keeps). Then the free share of the maps whose
samples stay as they were.

Run: `make bench` (or `.venv/bin/python bench/frontend_water.py`); the Trondheim rows need
../shared/data/charts.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import shapely
from _common import ROOT, header, write

from asvtraj.frontend import stages
from asvtraj.frontend.route import extract_route
from asvtraj.frontend.rrtstar import iteration_cap, plan_path
from asvtraj.frontend.water import CHANNEL_SHARE, FREE_SHARE_MAX, find_water
from asvtraj.geometry.obstacles import polygon_obstacles
from asvtraj.geometry.shapes import polyline_length
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.world.collision import build_world
from asvtraj.world.generate import random_scenario_data
from asvtraj.world.margins import plan_margins
from asvtraj.world.space import free_water, safety_radius

CHARTS = ROOT.parent / "shared" / "data" / "charts"
SEEDS = (0, 1, 2, 3, 4)
TRONDHEIM = """name: {name}
origin: {{lat: 63.4385, lon: 10.4000}}
area: {{x: [-1250, 1250], y: [-2000, 500]}}
start: {{x: {start[0]}, y: {start[1]}, heading_deg: 0}}
goal: {{x: {goal[0]}, y: {goal[1]}, heading_deg: 90}}
charts_from: ['{chart}']
"""


def _trondheim(name: str, start, goal, folder):
    path = folder / f"{name}.yaml"
    path.write_text(TRONDHEIM.format(name=name, start=start, goal=goal,
                                     chart=CHARTS / "Trondheim.gdb"))
    return load_scenario(path)


def _channel():
    bends = [(10, 10), (30, 10), (30, 22), (10, 22), (10, 34), (30, 34), (30, 46), (10, 46)]
    land = shapely.box(0, 0, 300, 300).difference(
        shapely.LineString(bends).buffer(3.0, join_style="mitre"))
    scenario = parse_scenario({"name": "channel", "area": {"x": [0, 300], "y": [0, 300]},
                               "start": {"x": 11, "y": 10, "heading_deg": 0},
                               "goal": {"x": 10, "y": 46, "heading_deg": 180}}, "channel")
    return replace(scenario, obstacles=tuple(polygon_obstacles(land)))


def _stage(scenario):
    world = build_world(scenario)
    margins = plan_margins(scenario, world, safety_radius(scenario.vessel, 0.0)
                           + stages.ROUTE_SLACK)
    stage = stages._Stage.of(scenario, world, margins, stages.RULES)
    ends = stages._ends(stage)
    start = stages._rrt_start(scenario, ends)
    goal = ends.arrival.point if ends.arrival else np.array(scenario.goal.xy)
    return stage, start, goal, stages._step(stage, scenario.planner)


def _share(stage) -> float:
    b = stage.space.bounds
    return float(free_water(stage.space).area) / (b.width * b.height)


def _rows(name: str, scenario) -> list[str]:
    stage, start, goal, step = _stage(scenario)
    space, n = stage.space, len(scenario.obstacles)
    cap = iteration_cap(stage.limits, step, n)
    share = _share(stage)
    rows = []
    for seed in SEEDS:
        rng = np.random.default_rng
        t = time.perf_counter()
        before = plan_path(space, start, goal, scenario.planner, rng(seed), cap=cap, step=step,
                           obstacles=n)
        before_s = time.perf_counter() - t
        t = time.perf_counter()
        water = find_water(space, start, goal)
        after = plan_path(space, start, goal, scenario.planner, rng(seed), cap=cap, step=step,
                          obstacles=n, water=water, channel_share=CHANNEL_SHARE)
        channel = water.route is not None and polyline_length(water.route) < after.cost
        path = water.route if channel else after.path
        after_s = time.perf_counter() - t
        length = polyline_length(extract_route(path, space, tighten_step=min(
            stages.TIGHTEN_STEP, 0.5 * step)).points) if len(path) else float("nan")
        before_words = (f"{before.status} ({before.iterations:,} it., {len(before.nodes):,} "
                        f"nodes, {before.cost:.0f} m)" if before.status.ok else
                        f"no_path ({before.iterations:,} it., {len(before.nodes):,} nodes)")
        after_words = (f"{after.status} ({after.iterations:,} it., first at "
                       f"{after.first_solution_iteration:,}, {after.cost:.0f} m)"
                       if after.status.ok else f"no_path ({after.iterations:,} it.)")
        rows.append(f"| {name} | {share:.3f} | {seed} | {before_words} | {before_s:.1f} | "
                    f"{after_words} | {'channel' if channel else 'RRT*'} | {length:.1f} | "
                    f"{after_s:.1f} |")
    return rows


def main() -> None:
    import tempfile
    from pathlib import Path

    rows: list[str] = []
    with tempfile.TemporaryDirectory() as folder:
        if CHARTS.is_dir():
            rows += _rows("Trondheim: canal -> harbour basin",
                          _trondheim("nidelva", (-100, -314), (-800, 300), Path(folder)))
            rows += _rows("Trondheim: harbour -> river bend",
                          _trondheim("river", (-4, 146), (-300, -1620), Path(folder)))
        rows += _rows("a 6 m channel through 300 m of land", _channel())
        helsinki = load_scenario(ROOT / "scenarios" / "helsinki.yaml")
        rows += _rows("scenarios/helsinki.yaml (keeps the rectangle)", helsinki)
    kept = []
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        kept.append(f"{path.stem} {_share(_stage(load_scenario(path))[0]):.2f}")
    for seed in range(4):
        data = random_scenario_data(np.random.default_rng(seed))
        kept.append(f"random map {seed} {_share(_stage(parse_scenario(data, 'r'))[0]):.2f}")
    lines = header("Front-end on mostly-land maps", "One process; per seed the RRT* sampling its "
                   "rectangle (before) and the free water (after) on the same space, cap and "
                   "step.")
    lines += [f"Where less than {FREE_SHARE_MAX:.3f} of the rectangle is free water for the "
              f"planner's disc, the RRT* samples the water (a share {CHANNEL_SHARE} of the "
              "samples on the channel's route until a path is found), and the route is the "
              "channel's where the RRT* ends with a longer path or none. *before*: the "
              "rectangle's samples (no_path was the run's end); *after*: the free water's, "
              "with the route it takes (RRT* or channel) and that route's length after the "
              "shortcut and tightening; times include finding the water and the channel.", "",
              "| map | free share | seed | before | s | after (RRT*) | route | route m | s |",
              "|---|---|---|---|---|---|---|---|---|", *rows, "",
              "Free share of the maps that keep the rectangle's samples (byte-identical "
              "runs): " + ", ".join(kept) + "."]
    write("frontend_water.md", lines)


if __name__ == "__main__":
    main()

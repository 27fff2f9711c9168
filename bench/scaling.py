"""Scaling benchmark: RRT* iterations per second against tree size and obstacle count, and
`compare` throughput with 1 and 2 worker processes.

Run: `make bench` (or `.venv/bin/python bench/scaling.py`).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from _common import header, write

from asvtraj.batch.compare import batch_jobs, run_batch
from asvtraj.frontend.rrtstar import plan_path
from asvtraj.geometry.obstacles import Cylinder
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import PlannerSettings
from asvtraj.world.collision import World
from asvtraj.world.generate import random_scenario_data
from asvtraj.world.space import DiscSpace

RUNS = 96  # compare runs per throughput measurement


REPEATS = 3  # runs of the tree-size measurement; each size reports the median


def tree_size_rates(iterations: int = 50_000) -> list[tuple[int, float]]:
    """Iterations per second around each tree size, from the timestamps of long runs (the
    median of :data:`REPEATS`: a window of a thousand iterations may hold a rebuild of the
    neighbour index, or a slow moment of the machine)."""
    rng = np.random.default_rng(0)
    obstacles = [Cylinder((float(x), float(y)), 1.5) for x, y in rng.uniform(10, 90, (10, 2))]
    space = DiscSpace(World(obstacles, Box(0, 100, 0, 100)), 0.5)
    settings = PlannerSettings(seed=0, iterations=iterations, step=4.0)
    sizes = (1_000, 5_000, 10_000, 20_000, 45_000)
    rates: dict[int, list[float]] = {size: [] for size in sizes}
    for _ in range(REPEATS):
        r = plan_path(space, (2, 2), (98, 98), settings, np.random.default_rng(0))
        nodes_at = np.linspace(1, len(r.nodes), r.iterations)  # nodes grow about linearly
        for size in sizes:
            i = int(np.searchsorted(nodes_at, size))
            lo, hi = max(i - 500, 1), min(i + 500, r.iterations - 1)
            rates[size].append((hi - lo) / (r.iteration_s[hi] - r.iteration_s[lo]))
    return [(size, float(np.median(rates[size]))) for size in sizes]


def obstacle_rates() -> list[tuple[int, float]]:
    out = []
    for count in (10, 100, 1_000):
        rng = np.random.default_rng(count)
        obstacles = [Cylinder((float(x), float(y)), 0.5) for x, y in
                     rng.uniform(5, 95, (count, 2))]
        obstacles.append(Cylinder((50.0, 50.0), 5.0))  # the diagonal blocked: RRT* must run
        space = DiscSpace(World(obstacles, Box(0, 100, 0, 100)), 0.5)
        settings = PlannerSettings(seed=0, iterations=3_000, step=4.0)
        start, goal = (1.0, 1.0), (99.0, 99.0)
        r = plan_path(space, start, goal, settings, np.random.default_rng(0))
        out.append((count, r.iterations / r.elapsed_s))
    return out


def compare_throughput(runs: int = RUNS) -> list[tuple[int, float]]:
    rng = np.random.default_rng(11)
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for i in range(runs // 2):
            data = random_scenario_data(rng, side=30.0, obstacles=4, name=f"t{i}")
            path = Path(tmp) / f"t{i}.yaml"
            path.write_text(yaml.safe_dump(data))
            paths.append(path)
        jobs = batch_jobs(paths, seeds=1)
        out = []
        for workers in (1, 2):
            started = time.perf_counter()
            run_batch(jobs, Path(tmp) / f"out{workers}", workers=workers, figures=False)
            out.append((workers, len(jobs) / (time.perf_counter() - started)))
        return out


def main() -> None:
    lines = header("Scaling benchmark", "RRT* in DiscSpace (capsule checks) on 100 x 100 m maps,"
                   " step 4 m; compare on random 30 x 30 m scenarios, no figures.")
    sizes = tree_size_rates()
    lines += [f"## RRT* iterations per second against tree size (10 obstacles, median of "
              f"{REPEATS} runs)", "",
              "| tree nodes | iterations / s | / rate at 1k |", "|---|---|---|"]
    lines += [f"| {n} | {rate:.0f} | {rate / sizes[0][1]:.2f} |" for n, rate in sizes]
    ratio = sizes[-1][1] / sizes[0][1]
    lines += ["", f"Target: the rate at 45-50k nodes at least half the rate at 1k: "
              f"{'met' if ratio >= 0.5 else 'missed'} ({ratio:.2f}).", ""]
    obstacles = obstacle_rates()
    lines += ["## RRT* iterations per second against obstacle count (3,000 iterations, one "
              "more obstacle at the centre)", "",
              "| obstacles | iterations / s |", "|---|---|"]
    lines += [f"| {n} | {rate:.0f} |" for n, rate in obstacles]
    throughput = compare_throughput()
    speedup = throughput[1][1] / throughput[0][1]
    lines += ["", "## compare throughput", "", "| workers | runs / s | speed-up |", "|---|---|---|"]
    lines += [f"| {w} | {rate:.2f} | {rate / throughput[0][1]:.2f} |" for w, rate in throughput]
    lines += ["", f"Target: 2 workers at least 1.8 times the throughput of 1: "
              f"{'met' if speedup >= 1.8 else 'missed'} ({speedup:.2f}), on a batch of "
              f"{RUNS} runs. One worker runs in this process; two are forked from a server "
              "process that has imported asvtraj once, and each pays its NLP builds once, "
              "which a longer batch amortises.", ""]
    write("scaling.md", lines)


if __name__ == "__main__":
    main()

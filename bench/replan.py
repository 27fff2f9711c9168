"""Re-planning in closed loop against targets that do not do what was predicted (issue 35):
the 22 Imazu cases and DNV's 55 encounter situations (bench/situations.py's scaling, where
the team's data folder is present), each planned once (min_control) and then sailed closed
loop on the simulated boat, re-planning every second as the vessels are observed
(``asvtraj.replanning``: AIS-like noise 0.5 m, latency 1 s), with the targets:

* ``predicted``: as predicted;
* ``turns``: each target changes course by a random angle in [-30, 30] deg at a random time
  (10-60 % of the plan's duration), drawn from the case's own seed;
* ``towards``: each target turns 30 deg towards own ship at 30 % of the plan's duration
  (a non-cooperative vessel: a stand-on vessel that does not stand on, a give-way vessel
  that turns into own ship).

Per case and mode: contact, the least hull-to-hull clearance to the targets as they really
sailed, the time own hull spent inside a target's ship domain, the re-plans' wall times, the
re-plans that found no safe plan (the boat then slows to a stop turning to starboard), and
the time lost: the last followed plan's arrival against a plan made in hindsight for the
true tracks (the same planner, the targets' real tracks given as timed tracks).

Run: `.venv/bin/python bench/replan.py [--dnv] [--cases N] [--modes towards,...]`, each case
in a process of its own, two at a time; `--dnv` adds DNV's 55 in the ``towards`` mode. A
closed-loop run takes 2-7 minutes (the tracking MPC every 0.2 s and a re-plan every second
over a 110 s crossing), so the 22 Imazu cases in three modes take about 4 hours on 2 cores:
not part of `make bench`. The table is rewritten after every case.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path

import numpy as np
from _common import header, write
from situations import DNV, IMAZU, default_cruise, dnv_cases, imazu

MODES = ("predicted", "turns", "towards")
TURN_MAX_DEG = 30.0
CASE_TIMEOUT_S = 1800.0


def _targets(run, mode: str, seed: int):  # noqa: ANN001, ANN202 (asvtraj's own types)
    from asvtraj.replanning.closed_loop import Target
    from asvtraj.replanning.sailed import Manoeuvre, manoeuvred

    plan = run.trajectory
    own_t = np.linspace(plan.t_start, plan.t_end, 200)
    own = plan.sample(own_t)[0][:, :2]
    rng = np.random.default_rng([seed, MODES.index(mode)])
    horizon = 3.0 * plan.duration + 120.0
    out = []
    for v in run.scenario.traffic:
        if mode == "predicted":
            out.append(Target(v))
            continue
        if mode == "turns":
            m = Manoeuvre("turns", float(rng.uniform(0.1, 0.6) * plan.duration),
                          float(rng.uniform(-TURN_MAX_DEG, TURN_MAX_DEG)))
        else:
            m = Manoeuvre("towards", 0.3 * plan.duration)
        out.append(manoeuvred(v, m, own, own_t, horizon))
    return out


def _case(name: str, mapping: dict, modes: tuple[str, ...], seed: int) -> dict:
    """Plan ``mapping`` once and sail it closed loop re-planning in each mode (a worker's
    task); the facts of each mode's run."""
    import asvtraj
    from asvtraj.pipeline import plan
    from asvtraj.replanning.closed_loop import ReplanSettings, sail_replanning
    from asvtraj.simulate.boat import SimBoat
    from asvtraj.traffic.clearance import hull_to_domain, hull_to_hull
    from asvtraj.world.collision import build_world

    scenario = asvtraj.load(mapping)
    started = time.perf_counter()
    (run,) = plan(scenario, ("min_control",))
    planning = time.perf_counter() - started
    if not run.status.ok:
        return {"name": name, "status": str(run.status), "reason": run.reason,
                "planning_s": planning, "modes": {}}
    world = build_world(scenario)
    boat = SimBoat.of(scenario.vessel, scenario.simulation, scenario.environment)
    domains = run.front.traffic.domains if run.front and run.front.traffic else ()
    v = scenario.vessel
    facts: dict[str, dict] = {}
    for mode in modes:
        targets = _targets(run, mode, seed)
        loop = sail_replanning(run, world, boat, targets, ReplanSettings(),
                               np.random.default_rng([seed, 35, MODES.index(mode)]))
        sailed = loop.run
        t, poses = sailed.t, sailed.state[:, :3]
        dt = np.diff(t, append=t[-1])
        least, inside = math.inf, 0.0
        for target, domain in zip(targets, domains or (None,) * len(targets), strict=True):
            gap = hull_to_hull(poses, t, v.length, v.width, target.vessel)
            seen = t >= target.appears_s
            if seen.any():
                least = min(least, float(gap[seen].min()))
            if domain is not None:
                outside = hull_to_domain(poses, t, v.length, v.width, target.vessel, domain)
                inside += float(dt[(outside < 0.0) & seen].sum())
        times = [r.solve_s for r in loop.replans]
        arrival = loop.plans[-1].t_end
        truth = replace(scenario, traffic=tuple(tg.vessel for tg in targets))
        (hindsight,) = plan(truth, ("min_control",))
        facts[mode] = {
            "contact": bool(sailed.metrics.collided),  # an obstacle, the edge or a vessel
            "least": least, "inside_s": inside, "replans": len(times),
            "median_s": float(np.median(times)) if times else None,
            "p99_s": float(np.percentile(times, 99)) if times else None,
            "max_s": max(times) if times else None, "times": times,
            "failed": len(loop.conflicts),
            "arrival": arrival, "planned": run.trajectory.t_end,
            "hindsight": hindsight.trajectory.t_end if hindsight.status.ok else None}
    return {"name": name, "status": "ok", "reason": None, "planning_s": planning,
            "modes": facts}


def _fmt(x: float | None, spec: str = ".2f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else \
        format(x, spec)


def _rows(done: dict[str, dict]) -> list[str]:
    rows = []
    for name in sorted(done):
        d = done[name]
        if d["status"] != "ok":
            reason = (d["reason"] or "").replace("|", "/")[:120]
            rows.append(f"| {name} | - | {d['status']}: {reason} | | | | | | |")
            continue
        for mode, f in d["modes"].items():
            lost = None if f["hindsight"] is None else \
                100.0 * (f["arrival"] - f["hindsight"]) / f["hindsight"]
            rows.append(
                f"| {name} | {mode} | {'**contact**' if f['contact'] else 'none'} | "
                f"{_fmt(f['least'])} | {_fmt(f['inside_s'], '.1f')} | {f['replans']} | "
                f"{_fmt(f['median_s'], '.3f')} / {_fmt(f['p99_s'], '.3f')} | {f['failed']} | "
                f"{_fmt(lost, '+.1f')} |")
    return rows


def _totals(done: dict[str, dict]) -> list[str]:
    runs = [(n, m, f) for n, d in done.items() for m, f in d["modes"].items()]
    if not runs:
        return ["No case finished yet.", ""]
    times = [s for _, _, f in runs for s in f["times"]]
    lines = [f"{len(done)} cases, {len(runs)} closed-loop runs.", ""]
    for mode in MODES:
        of = [f for _, m, f in runs if m == mode]
        if not of:
            continue
        lost = [100.0 * (f["arrival"] - f["hindsight"]) / f["hindsight"] for f in of
                if f["hindsight"]]
        lines.append(
            f"* `{mode}`: {len(of)} runs, {sum(f['contact'] for f in of)} contacts, "
            f"{sum(f['inside_s'] > 0 for f in of)} inside a domain at some time (most "
            f"{max(f['inside_s'] for f in of):.1f} s), least clearance "
            f"{min(f['least'] for f in of):.2f} m, {sum(f['failed'] for f in of)} re-plans "
            f"without a safe plan; time lost against hindsight median "
            f"{np.median(lost):+.1f} %, most {max(lost):+.1f} %." if lost else
            f"* `{mode}`: {len(of)} runs.")
    if times:
        lines += ["", f"Re-plan wall time over {len(times)} re-plans: median "
                  f"{np.median(times):.3f} s, p95 {np.percentile(times, 95):.3f} s, p99 "
                  f"{np.percentile(times, 99):.3f} s, max {max(times):.3f} s (targets: median "
                  "<= 0.2 s, p99 <= 1 s).", ""]
    not_ok = [n for n, d in done.items() if d["status"] != "ok"]
    if not_ok:
        lines += [f"Not planned: {', '.join(sorted(not_ok))}.", ""]
    return lines


def main() -> None:
    sys.path.insert(0, str(Path(__file__).parent))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dnv", action="store_true", help="add DNV's 55 (towards mode)")
    parser.add_argument("--cases", type=int, default=None, help="only the first N Imazu")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--modes", default=",".join(MODES),
                        help="the target modes, comma-separated (default: all three)")
    args = parser.parse_args()
    cruise = default_cruise()
    modes = tuple(m for m in args.modes.split(",") if m in MODES)
    jobs: dict[str, tuple[dict, tuple[str, ...]]] = {
        f"imazu{c:02d}": (imazu(c, cruise), modes) for c in sorted(IMAZU)[:args.cases]}
    if args.dnv and DNV.exists():
        jobs |= {n: (m, ("towards",)) for n, m in dnv_cases(DNV, cruise).items()}
    lines = header("Re-planning in closed loop (issue 35)", (
        "Each case planned once (min_control) and sailed closed loop on the simulated boat, "
        "re-planning every 1 s and on a deviation as the targets are observed (noise 0.5 m, "
        "latency 1 s; `bench/replan.py`, its docstring for the modes). Least clearance is "
        "hull to hull against the targets as they really sailed; inside s is the time own "
        "hull spent inside a target's ship domain; re-plan s is the wall time (median / "
        f"p99, {args.workers} case(s) at a time on {os.cpu_count()} cores); contact is any "
        "contact of the sailed run (an obstacle, the area's edge or a vessel: least clearance "
        "says which it was not); lost is the last plan's arrival against a plan made in "
        "hindsight for the true tracks."))
    table = ["| case | targets | contact | least clearance m | inside s | re-plans | "
             "re-plan s (median / p99) | no safe plan | lost % |", "|" + "---|" * 9]
    done: dict[str, dict] = {}
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(args.workers, mp_context=ctx, max_tasks_per_child=1) as pool:
        futures = {pool.submit(_case, name, m, modes, 0): name
                   for name, (m, modes) in jobs.items()}
        for future in as_completed(futures):
            name = futures[future]
            try:
                done[name] = future.result(timeout=CASE_TIMEOUT_S)
            except Exception as exc:  # noqa: BLE001 (a case's failure is a row, not the end)
                done[name] = {"name": name, "status": "crashed", "reason": repr(exc),
                              "planning_s": 0.0, "modes": {}}
            write("replan.md", lines + _totals(done) + table + _rows(done))


if __name__ == "__main__":
    main()

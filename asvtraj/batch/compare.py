"""Batches: scenarios x objectives x seeds, run in parallel, tabulated.

Each run is one :func:`asvtraj.pipeline.plan` call in a worker process, writing its own folder
``DIR/runs/<name>/<mode>-seed<k>/<objective>/`` (names made unique within the batch, so no
two workers ever write into the same folder). A run that fails -- bad input, no path,
infeasible -- is a row with its status word and reason, never the end of the batch. The
table goes to ``DIR/comparison.csv`` and ``DIR/comparison.md``, a chart to
``DIR/comparison.png``.

With no scenario, :func:`paper_jobs` reproduces the paper's Table I: the paper's own rows
(quoted) beside ours for ``paper_fixed.yaml`` (the paper's waypoints and corridors) in
sequential and joint mode and ``paper.yaml`` through our own front-end.
"""

from __future__ import annotations

import csv
import math
import re
import statistics
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import as_completed
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from asvtraj.errors import ScenarioError, Status
from asvtraj.output.run_files import write_run
from asvtraj.pipeline import plan, with_budget
from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.records import OBJECTIVES
from asvtraj.workers import pool as worker_pool
from asvtraj.world.collision import build_world
from asvtraj.world.space import check_endpoints

PACKAGE_ROOT = Path(__file__).resolve().parents[2]
PAPER_SCENARIOS = PACKAGE_ROOT / "scenarios"

# The paper's Table I and Sec. V-B (Wang et al. 2018 gives no segment times).
PAPER_ROWS = (
    {"label": "Wang et al. 2018 (quoted)", "avg_speed": 0.269, "min_obstacle_distance": 0.0,
     "avg_control_input": 3.0},
    {"label": "paper: minimum control input (quoted)", "objective": "min_control",
     "avg_speed": 0.4512, "min_obstacle_distance": 1.22, "avg_control_input": 8.3,
     "total_time": 49.21, "segment_times": [14.76, 10.01, 10.36, 14.07]},
    {"label": "paper: minimum acceleration (quoted)", "objective": "min_acceleration",
     "avg_speed": 0.503, "min_obstacle_distance": 0.53, "avg_control_input": 10.21,
     "total_time": 48.12, "segment_times": [13.75, 6.88, 13.70, 13.79]},
)

COLUMNS = ("label", "scenario", "objective", "mode", "seed", "status", "avg_speed",
           "min_obstacle_distance", "min_hull_clearance", "avg_control_input", "total_time",
           "segment_times", "path_length", "waypoints", "max_drift_m", "fallback", "solve_s",
           "total_s", "folder", "reason",
           # how the plan sails (summary.json's quality and objective_function blocks)
           "objective_value", "time_term", "time_weight", "turning_deg", "route_turning_deg",
           "median_speed", "least_speed_underway", "reversals", "thrust_reversals",
           "least_margin_m",
           # with other vessels: the least hull-to-hull distance, and the COLREGs broken
           "min_traffic_clearance", "colregs_broken")
TIMING_COLUMNS = ("solve_s", "total_s")


@dataclass(frozen=True)
class Job:
    """One run: a scenario file, an objective, a seed, a mode (None: the scenario's), the
    RRT*'s budget (None: the scenario's) and whether to sail the plan on the simulator."""

    path: str
    objective: str
    seed: int | None
    mode: str | None
    label: str
    folder: str  # relative to the batch's output folder
    iterations: int | None = None
    time_budget_s: float | None = None
    simulate: bool = False
    problem: str | None = None  # why the file is bad input, found once before the batch
    name: str | None = None  # and the scenario's name, if the file loaded


def run_job(job: Job, out: str, figures: bool = True) -> dict[str, object]:
    """Run one job and return its table row (never raises for a planning or input error)."""
    row: dict[str, object] = {"label": job.label, "scenario": Path(job.path).stem,
                              "objective": job.objective, "mode": job.mode or "",
                              "seed": job.seed, "folder": job.folder}
    if job.problem is not None:
        return {**row, "scenario": job.name or row["scenario"], "status": Status.BAD_INPUT,
                "reason": job.problem}
    try:
        s = with_budget(load_scenario(job.path), job.iterations, job.time_budget_s)
        row["scenario"] = s.name
        [result] = plan(s, (job.objective,), seed=job.seed, mode=job.mode,
                        simulate=job.simulate)
        write_run(result, Path(out), folder=job.folder, figures=figures)
    except ScenarioError as exc:
        return {**row, "status": Status.BAD_INPUT, "reason": str(exc)}
    except Exception as exc:  # noqa: BLE001 - a broken run is a row, not a crashed batch
        return {**row, "status": Status.ERROR, "reason": f"{type(exc).__name__}: {exc}"}
    v = result.verification
    row.update({
        "mode": result.mode, "seed": result.seed, "status": result.status,
        "reason": result.reason or "",
        "avg_speed": v and v.avg_speed, "min_obstacle_distance": v and v.min_obstacle_distance,
        "min_hull_clearance": v and v.min_hull_clearance,
        "avg_control_input": v and v.avg_control_input, "total_time": v and v.total_time,
        "path_length": v and v.path_length, "max_drift_m": v and v.max_drift_m,
        "segment_times": None if result.trajectory is None else
        result.trajectory.segment_times,
        "waypoints": None if result.route is None else len(result.route) - 2,
        "solve_s": result.timings.get("solve_s"), "total_s": result.timings.get("total_s"),
        "fallback": "joint" if result.fallback else "",
    })
    if result.problem is not None:
        row.update({"objective_value": result.cost,
                    "time_term": result.problem.time_term,
                    "time_weight": result.problem.weight})
    if result.quality is not None:
        row.update(result.quality.as_dict())
    if result.margin_kept is not None:
        row["least_margin_m"] = result.margin_kept.least
    if result.traffic is not None:
        row["min_traffic_clearance"] = result.traffic.min_clearance
        row["colregs_broken"] = "; ".join(result.traffic.broken)
    return row


def _unique_folders(jobs: list[Job]) -> list[Job]:
    """Give every job its own folder (``folder/objective``), whatever the scenarios are
    called: a second scenario file with the same name gets ``-2``, and so on."""
    seen: dict[tuple[str, str], int] = {}
    out = []
    for job in jobs:
        key = (job.folder, job.objective)
        seen[key] = seen.get(key, 0) + 1
        folder = job.folder if seen[key] == 1 else f"{job.folder}-{seen[key]}"
        out.append(replace(job, folder=folder))
    return out


def _identity(path: str) -> tuple[str, int, str | None, bool]:
    """A scenario's name and planner seed, what is wrong with it (None: nothing), checked as
    ``asvtraj validate`` checks it (the schema, the files it names, the start's and goal's
    hulls), and whether it loaded; a file that does not load gets a safe name made from its
    file name. A bad file's runs end as bad_input rows and write nothing."""
    try:
        s = load_scenario(path)
    except ScenarioError as exc:
        name = re.sub(r"[^a-z0-9_-]+", "-", Path(path).stem.lower()).strip("-")
        return name or "scenario", 0, str(exc), False
    try:
        check_endpoints(s, build_world(s))
    except ScenarioError as exc:
        return s.name, s.planner.seed, str(exc), True
    return s.name, s.planner.seed, None, True


def batch_jobs(paths: Sequence[str | Path], seeds: int, objectives: Sequence[str] = OBJECTIVES,
               mode: str | None = None, **options: Any) -> list[Job]:  # Job's own fields
    """scenarios x objectives x seeds; seed k of a scenario is its planner seed + k.
    ``options`` (iterations, time_budget_s, simulate) go to every job. Each file is checked
    once here: a bad one's jobs carry its problem and are rows without a run."""
    jobs = []
    for path in paths:
        name, base, problem, loaded = _identity(str(path))
        for k in range(seeds):
            for objective in objectives:
                jobs.append(Job(str(path), objective, base + k, mode, f"{name} seed {base + k}",
                                f"runs/{name}-seed{base + k}", **options, problem=problem,
                                name=name if loaded else None))
    return _unique_folders(jobs)


def paper_jobs() -> list[Job]:
    """Our rows of the paper's table."""
    fixed, own = str(PAPER_SCENARIOS / "paper_fixed.yaml"), str(PAPER_SCENARIOS / "paper.yaml")
    jobs = []
    for path, mode, label, folder in (
            (fixed, "sequential", "asvtraj: paper's waypoints, sequential", "sequential"),
            (fixed, "joint", "asvtraj: paper's waypoints, joint", "joint"),
            (own, None, "asvtraj: own front-end, defaults", "defaults")):
        for objective in OBJECTIVES:
            jobs.append(Job(path, objective, None, mode, label,
                            f"runs/{Path(path).stem}-{folder}"))
    return _unique_folders(jobs)


EXECUTORS = ("process", "dask")


def run_batch(jobs: Sequence[Job], out: Path, workers: int = 1,
              progress: Callable[[int, int], None] | None = None,
              figures: bool = True, executor: str = "process",
              scheduler: str | None = None) -> list[dict[str, object]]:
    """Run ``jobs`` on ``workers`` processes (``executor="process"``; one worker runs them in
    this process), or on a Dask cluster (``"dask"``: the one at ``scheduler``, or a local one
    of ``workers`` processes); rows come back in job order, whatever ran them."""
    out.mkdir(parents=True, exist_ok=True)
    if executor == "dask":
        return _run_dask(jobs, out, workers, progress, figures, scheduler)
    rows: list[dict[str, object] | None] = [None] * len(jobs)
    if workers <= 1:
        for i, job in enumerate(jobs):
            rows[i] = run_job(job, str(out), figures)
            if progress:
                progress(i + 1, len(jobs))
    else:
        with worker_pool(workers, ["asvtraj.batch.compare"]) as pool:
            futures = {pool.submit(run_job, job, str(out), figures): i
                       for i, job in enumerate(jobs)}
            for done, future in enumerate(as_completed(futures), start=1):
                rows[futures[future]] = future.result()
                if progress:
                    progress(done, len(jobs))
    return [r for r in rows if r is not None]


def _run_dask(jobs: Sequence[Job], out: Path, workers: int,
              progress: Callable[[int, int], None] | None, figures: bool,
              scheduler: str | None) -> list[dict[str, object]]:
    """The batch on dask.distributed: workers need asvtraj installed and ``out`` on a shared
    file system (the rows come back to the client, the run folders are written by the
    workers)."""
    try:
        from distributed import Client, LocalCluster
        from distributed import as_completed as dask_completed
    except ImportError:  # pragma: no cover - depends on the install
        raise ImportError("the dask executor needs the `dask` extra: "
                          "pip install 'asvtraj[dask]'") from None
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=max(workers, 1), threads_per_worker=1,
                               processes=True, dashboard_address=None)
    client = Client(cluster if cluster is not None else scheduler)
    try:
        futures = client.map(run_job, list(jobs), out=str(out.resolve()), figures=figures,
                             pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        rows: list[dict[str, object] | None] = [None] * len(jobs)
        for done, future in enumerate(dask_completed(futures), start=1):
            rows[index[future.key]] = future.result()
            if progress:
                progress(done, len(jobs))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return [r for r in rows if r is not None]


def _cell(value: object, decimals: int = 4) -> str:
    if value is None or value == "":
        return ""
    if isinstance(value, float):
        return f"{value:.{decimals}f}" if math.isfinite(value) else ""
    if isinstance(value, (list, tuple)):
        if len(value) > 8:  # a long chain: how many, and their range
            return f"{len(value)} segments, {min(value):.2f}-{max(value):.2f}"
        return " ".join(f"{v:.2f}" for v in value)
    return str(value)


def write_table(rows: Sequence[dict[str, object]], out: Path,
                quoted: Sequence[dict[str, object]] = (),
                title: str = "asvtraj comparison") -> None:
    """``comparison.csv`` (every column, ours only), ``comparison.md`` (quoted rows first)
    and ``comparison.png``."""
    with (out / "comparison.csv").open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(COLUMNS)
        for row in rows:
            writer.writerow([_csv_value(row.get(c)) for c in COLUMNS])
    head = ("run", "status", "avg speed m/s", "min obstacle dist m", "min hull clearance m",
            "avg control input", "total time s", "segment times s", "solve s")
    lines = [f"# {title}", "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    for row in [*quoted, *rows]:
        lines.append("| " + " | ".join([
            str(row.get("label", "")) + (f" ({row['objective']})" if row.get("objective")
                                         and row.get("status") else ""),
            str(row.get("status", "quoted"))
            + (" (solved jointly after sequential failed)" if row.get("fallback") else ""),
            _cell(row.get("avg_speed")), _cell(row.get("min_obstacle_distance"), 2),
            _cell(row.get("min_hull_clearance"), 2), _cell(row.get("avg_control_input"), 2),
            _cell(row.get("total_time"), 2), _cell(row.get("segment_times")),
            _cell(row.get("solve_s"), 3)]) + " |")
    lines += _spread_lines(rows)
    failures = [r for r in rows if r.get("status") not in (Status.OK, None)]
    if failures:
        lines += ["", "Failed runs:", ""]
        told: set[str] = set()  # a bad file once, for all its runs
        for r in failures:
            reason = "; ".join(str(r.get("reason", "")).splitlines())
            if r.get("status") == Status.BAD_INPUT:
                if reason in told:
                    continue
                told.add(reason)
                runs = sum(o.get("status") == Status.BAD_INPUT and
                           "; ".join(str(o.get("reason", "")).splitlines()) == reason
                           for o in rows)
                label = re.sub(r" seed \d+$", "", str(r["label"]))
                lines.append(f"- {label} (all {runs} runs): {r['status']}: {reason}"
                             if runs > 1 else
                             f"- {r['label']} ({r['objective']}): {r['status']}: {reason}")
                continue
            lines.append(f"- {r['label']} ({r['objective']}): {r['status']}: {reason}")
    (out / "comparison.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    _chart(rows, quoted, out / "comparison.png", title)


SPREAD_METRICS = (("avg_speed", "avg speed m/s", 4), ("min_hull_clearance",
                                                      "min hull clearance m", 3),
                  ("avg_control_input", "avg control input", 2),
                  ("total_time", "total time s", 2), ("turning_deg", "turning deg", 0))


def groups(rows: Sequence[dict[str, object]]
           ) -> dict[tuple[str, str], list[dict[str, object]]]:
    """Rows by (label, objective), in first-seen order: the seeds of one scenario."""
    out: dict[tuple[str, str], list[dict[str, object]]] = {}
    for row in rows:
        label = re.sub(r" seed \d+$", "", str(row.get("label", "")))
        out.setdefault((label, str(row.get("objective", ""))), []).append(row)
    return out


def mean_sd(rows: Sequence[Mapping[str, object]], key: str) -> tuple[float, float, int] | None:
    """Mean, sample standard deviation and count of ``key`` over the successful ``rows``."""
    values = [float(v) for r in rows if r.get("status") == Status.OK
              and isinstance(v := r.get(key), (int, float)) and math.isfinite(float(v))]
    if not values:
        return None
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return statistics.fmean(values), sd, len(values)


def _spread_lines(rows: Sequence[dict[str, object]]) -> list[str]:
    """comparison.md's per-scenario table when a scenario ran with several seeds."""
    grouped = {k: v for k, v in groups(rows).items() if len(v) > 1}
    if not grouped:
        return []
    head = ["run", "seeds ok", *(name + " (mean ± sd)" for _, name, _ in SPREAD_METRICS)]
    lines = ["", "Across seeds:", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (label, objective), members in grouped.items():
        ok = sum(r.get("status") == Status.OK for r in members)
        cells = []
        for key, _, digits in SPREAD_METRICS:
            stat = mean_sd(members, key)
            cells.append("" if stat is None else f"{stat[0]:.{digits}f} ± {stat[1]:.{digits}f}")
        lines.append("| " + " | ".join([f"{label} ({objective})", f"{ok} of {len(members)}",
                                        *cells]) + " |")
    return lines


def _csv_value(value: object) -> object:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.10g}"
    if isinstance(value, (list, tuple)):
        return " ".join(f"{v:.10g}" for v in value)
    return value


def _chart(rows, quoted, path: Path, title: str) -> None:
    from asvtraj.output.plots import bar_chart
    from asvtraj.output.style import save

    entries = [{**q, "quoted": True} for q in quoted]
    for (label, objective), members in groups(rows).items():
        entry: dict[str, object] = {"label": f"{label} ({objective})", "objective": objective}
        ok = [r for r in members if r.get("status") == Status.OK]
        if not ok:  # failed: a row that says so, not a silent gap
            entry["failed"] = ", ".join(sorted({str(r.get("status")) for r in members}))
        for key in ("avg_speed", "min_obstacle_distance", "min_hull_clearance",
                    "avg_control_input", "total_time"):
            stat = mean_sd(members, key)
            if stat is not None:
                entry[key], entry[key + "_sd"] = stat[0], stat[1] if len(members) > 1 else None
        if len(members) > 1:
            entry["label"] += f", {len(ok)} of {len(members)} seeds ok"
        entries.append(entry)
    save(bar_chart(entries, title), path)


def read_table(path: Path) -> list[dict[str, str]]:
    """The rows of a ``comparison.csv``."""
    with path.open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))

"""The files a run writes (``CONTRACT.md``): ``trajectory.csv``, ``summary.json``, ``map.png``,
``states.png`` in ``DIR/<scenario>/<objective>/``.

A run is written into a hidden temporary folder beside its final place and renamed into place
only when every file is complete, so an interrupted or failed write never leaves a
half-written folder. A failed objective gets a folder with ``summary.json`` (its status word
and reason), ``map.png`` when the front-end got that far, and, when a trajectory was found but
failed verification, ``rejected_trajectory.csv``: it never looks like a success, because it
has no ``trajectory.csv``.
"""

from __future__ import annotations

import csv
import json
import math
import os
import platform
import shutil
import uuid
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as dist_version
from pathlib import Path

import casadi
import numpy as np

from asvtraj import __version__
from asvtraj.geo import LocalFrame
from asvtraj.pipeline import PlanResult
from asvtraj.plots import map_figure, save, states_figure, tracking_figure, trials_figure
from asvtraj.tolerances import DISCRETISATION_ALLOWANCE

CSV_HEADER = ("segment", "t", "x", "y", "psi", "u", "v", "r", "u_dot", "v_dot", "r_dot",
              "tau_u", "tau_r", "F1", "F2")


SIGNIFICANT_DIGITS = 10  # of every number in summary.json, as in trajectory.csv


def _num(value: float | None) -> float | None:
    """A number for JSON: rounded to :data:`SIGNIFICANT_DIGITS` (so a degree conversion or a
    sum does not end in ...999996), and null for inf or NaN, which JSON has not."""
    if value is None:
        return None
    value = float(value)
    return float(f"{value:.{SIGNIFICANT_DIGITS}g}") if math.isfinite(value) else None


GEO_COLUMNS = ("lat", "lon")  # appended when the scenario has an origin


def write_rows(rows: list[list[object]], path: Path, frame: LocalFrame | None = None) -> None:
    """Rows of :data:`CSV_HEADER` (segment, then floats) to ``path``, 10 significant digits;
    with a ``frame``, each row's position also as WGS84 lat, lon (degrees, 1e-9)."""
    header = CSV_HEADER + (GEO_COLUMNS if frame is not None else ())
    if frame is not None and rows:
        lat, lon = frame.to_geodetic([r[2] for r in rows], [r[3] for r in rows])
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(header)
        for i, row in enumerate(rows):
            geo = [f"{lat[i]:.9f}", f"{lon[i]:.9f}"] if frame is not None else []
            writer.writerow([int(row[0]), *(f"{v:.10g}" for v in row[1:]), *geo])


def write_csv(result: PlanResult, path: Path) -> None:
    """One row per collocation point, in time order; junction knots appear in both segments."""
    seg, t, x, F, xdot, tau = result.back.trajectory.knots()  # noqa: N806
    rows = [[seg[i], t[i], *x[i], *xdot[i, 3:6], *tau[i], *F[i]] for i in range(len(t))]
    write_rows(rows, path, result.scenario.origin)


EXPERIMENT_HEADER = ("t", "x", "y", "psi", "u", "v", "r", "F1_cmd", "F2_cmd", "F1", "F2",
                     "x_ref", "y_ref", "psi_ref", "cross_track", "tracking_error",
                     "heading_error", "hull_clearance")


def write_experiment_csv(run, path: Path) -> None:
    """A simulated run, one row per controller step (u, v over ground, in the body frame)."""
    hull = np.where(np.isfinite(run.hull_clearance), run.hull_clearance, np.nan)
    columns = np.column_stack([run.t, run.state, run.thrust_cmd, run.thrust, run.reference,
                               run.cross_track, run.tracking_error, run.heading_error, hull])
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(EXPERIMENT_HEADER)
        for row in columns:
            writer.writerow([f"{v:.8g}" if math.isfinite(v) else "" for v in row])


def write_trials_csv(trials, path: Path) -> None:
    """One row per Monte-Carlo trial: what was drawn, and how the run went."""
    rows = [t.row for t in trials.runs]
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.8g}" if isinstance(v, float) else
                                 "" if v is None else v) for k, v in row.items()})


def _versions() -> dict[str, str]:
    out = {"asvtraj": __version__, "casadi": casadi.__version__,
           "python": platform.python_version(), "numpy": np.__version__}
    for name in ("python-fcl", "scipy"):
        try:
            out[name] = dist_version(name)
        except PackageNotFoundError:  # pragma: no cover
            out[name] = "unknown"
    return out


def summary(result: PlanResult) -> dict[str, object]:
    """The ``summary.json`` mapping: the contract's keys, then ours (docs/formats.md)."""
    s = result.scenario
    front, back, ver = result.front, result.back, result.verification
    junctions = [] if front is None else front.junctions.tolist()
    if back is not None:  # where the segments meet as sailed
        junctions = [seg.x[-1, :2].tolist() for seg in back.trajectory.segments[:-1]]
    out: dict[str, object] = {
        "scenario": s.name,
        "objective": result.objective,
        "status": result.status,
        "model": result.model,
        "vessel": s.vessel.as_dict(),
        "waypoints": junctions,
        "corridors": [] if front is None else [c.as_dict() for c in front.corridors],
        "segment_times": [] if back is None else back.trajectory.segment_times,
        "total_time": None if ver is None else ver.total_time,
        "path_length": None if ver is None else ver.path_length,
        "avg_speed": None if ver is None else ver.avg_speed,
        "min_obstacle_distance": None if ver is None else ver.min_obstacle_distance,
        "min_hull_clearance": None if ver is None else ver.min_hull_clearance,
        "avg_control_input": None if ver is None else ver.avg_control_input,
        "timings": {k: round(float(v), 6) for k, v in result.timings.items()},
        # Ours, beyond the contract:
        "reason": result.reason,
        "failed_segment": result.failed_segment,
        "mode": result.mode,
        "seed": result.seed,
        "version": __version__,
        "versions": _versions(),
        "source": s.source,
        "number_precision": f"{SIGNIFICANT_DIGITS} significant digits",
        "origin": None if s.origin is None else s.origin.as_dict(),
        "area": s.area.as_dict(),
        "obstacles": [o.as_dict() for o in s.obstacles],
        "environment": {"current_vector": list(s.environment.current),
                        "wind_vector": list(s.environment.wind)},
        "limits": {"surge": list(s.limits.surge), "sway": list(s.limits.sway),
                   "yaw_rate_deg": [math.degrees(r) for r in s.limits.yaw_rate],
                   "segment_time_max": s.limits.segment_time_max},
    }
    if front is not None:
        out["frontend"] = {
            "given_waypoints": s.waypoints is not None,
            "given_corridors": s.corridors is not None,
            "safety_radius": front.safety_radius,
            "route_radius": front.route_radius,
            "margin": s.planner.margin,  # as given (null: the default, asvtraj.margins)
            "discretisation_allowance": DISCRETISATION_ALLOWANCE,
            "route": front.route.tolist(),
            "route_length": float(np.linalg.norm(np.diff(front.route, axis=0), axis=1).sum()),
            "junctions": front.junctions.tolist(),  # as the front-end placed them
            # Straight legs out of / into a berth (asvtraj.berth); None: not needed.
            "departure": None if front.departure is None else front.departure.as_dict(),
            "arrival": None if front.arrival is None else front.arrival.as_dict(),
        }
        if front.rrt is not None:
            r = front.rrt
            out["frontend"].update({
                "planner": s.planner.variant, "iterations": r.iterations, "stopped": r.stopped,
                "iteration_cap": r.cap, "step": r.step, "rrt_cost": r.cost,
                "first_solution_iteration": r.first_solution_iteration,
                "tree_nodes": int(len(r.nodes)), "edge_checks": r.edge_checks,
                "gamma": r.gamma})
        if front.margins is not None:
            kept = result.margin_kept
            out["frontend"]["margins"] = {
                **front.margins.as_dict(),
                "kept_along_trajectory": None if kept is None else kept.as_dict(),
                "summary": result.margin_line()}
        out["segments"] = [seg.as_dict() for seg in front.segments]
    if result.problem is not None:
        p = result.problem
        out["objective_function"] = {
            "name": p.objective, "formulation": p.formulation, "time_term": p.time_term,
            "time_weight": p.weight, "value": None if back is None else back.cost,
            **({"cruise_speed": p.cruise_speed, "turn_cost_s_per_rad": p.turn_s,
                "thrust_rate_cost_s": p.thrust_rate_s,
                "thrust_weight": p.thrust_weight if p.objective == "min_acceleration"
                else None} if p.formulation == "asvtraj" else {})}
    if back is not None:
        out["backend"] = {
            "mode": back.mode, "fallback": back.fallback, "time_weight": back.time_weight,
            "intervals": back.intervals, "cost": back.cost,
            "solves": [{"segment": sv.index, "status": sv.status,
                        "solver_status": sv.solver_status, "iterations": sv.iterations,
                        "attempts": sv.attempts, "solve_s": round(sv.solve_s, 6),
                        "cost": sv.cost} for sv in back.solves],
        }
    if result.quality is not None:
        out["quality"] = result.quality.as_dict()
    if result.experiment is not None:
        out["experiment"] = result.experiment.as_dict()
    if ver is not None:
        out["verification"] = ver.as_dict()
    timings = out.pop("timings")
    out = _clean(out)
    out["timings"] = timings
    return {k: out[k] for k in _ORDER(out)}


def _ORDER(out: dict[str, object]) -> list[str]:  # noqa: N802
    """The contract's keys first, in its order, then ours."""
    first = ["scenario", "objective", "status", "model", "vessel", "waypoints", "corridors",
             "segment_times", "total_time", "path_length", "avg_speed",
             "min_obstacle_distance", "min_hull_clearance", "avg_control_input", "timings"]
    return first + [k for k in out if k not in first]


def _clean(value: object) -> object:
    """Nested data with JSON-safe numbers (inf and NaN become null)."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return _num(float(value))
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_run(result: PlanResult, out: Path, folder: str | None = None,
              figures: bool = True, finish: Callable[[Path], object] | None = None) -> Path:
    """Write one objective's folder, ``out/<folder or scenario name>/<objective>``,
    atomically; return its final path. ``figures=False`` skips the PNGs (the slowest part,
    for large batches); ``finish`` adds files (the exports) to the complete folder before it
    is moved into place."""
    folder = Path(out) / (folder or result.scenario.name)
    final = folder / result.objective
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".{result.objective}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        if result.back is not None:
            # A trajectory that failed its checks is kept for inspection, under a name that
            # no reader takes for a result.
            name = "trajectory.csv" if result.ok else "rejected_trajectory.csv"
            write_csv(result, tmp / name)
            if figures:
                save(states_figure(result), tmp / "states.png")
        if result.front is not None and figures:
            save(map_figure(result), tmp / "map.png")
        if result.experiment is not None:
            write_experiment_csv(result.experiment.closed, tmp / "experiment.csv")
            write_experiment_csv(result.experiment.open, tmp / "open_loop.csv")
            if figures:
                save(tracking_figure(result), tmp / "tracking.png")
            if result.experiment.trials is not None:
                write_trials_csv(result.experiment.trials, tmp / "trials.csv")
                if figures:
                    save(trials_figure(result), tmp / "trials.png")
        text = json.dumps(summary(result), indent=2, allow_nan=False)
        (tmp / "summary.json").write_text(text + "\n", encoding="utf-8")
        if finish is not None:
            finish(tmp)
        old = None
        if final.exists():
            old = folder / f".{result.objective}.old-{uuid.uuid4().hex[:8]}"
            os.replace(final, old)
        os.replace(tmp, final)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final

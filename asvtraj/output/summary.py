"""The ``summary.json`` mapping (docs/formats.md): the documented keys first, in their order, then
ours (``docs/formats.md``); numbers to :data:`SIGNIFICANT_DIGITS`, inf and NaN as null.
"""

from __future__ import annotations

import math
import platform
from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as dist_version
from typing import cast

import casadi
import numpy as np

from asvtraj import __version__
from asvtraj.check.traffic import summary_records, vessel_record
from asvtraj.output.console import margin_line
from asvtraj.pipeline import PlanResult
from asvtraj.tolerances import DISCRETISATION_ALLOWANCE, PRINTED_ZERO
from asvtraj.traffic.fairways import RouteNote

SIGNIFICANT_DIGITS = 10  # of every number in summary.json, as in trajectory.csv


def _num(value: float | None) -> float | None:
    """A number for JSON: rounded to :data:`SIGNIFICANT_DIGITS` (so a degree conversion or a
    sum does not end in ...999996), and null for inf or NaN, which JSON has not."""
    if value is None:
        return None
    value = float(value)
    if not math.isfinite(value):
        return None
    return 0.0 if abs(value) < PRINTED_ZERO else float(f"{value:.{SIGNIFICANT_DIGITS}g}")


def _versions() -> dict[str, str]:
    out = {"asvtraj": __version__,
           "casadi": casadi.__version__,  # type: ignore[attr-defined]  # not in its stubs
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
        "mode": result.mode,  # as solved; mode_requested as asked
        "mode_requested": result.mode_requested or result.mode,
        "fallback": None if back is None else back.fallback,
        "seed": result.seed,
        "version": __version__,
        "versions": _versions(),
        "source": s.source,
        # The credits the data's licences ask for (charts, GeoJSON); only when data was read.
        **({"attribution": list(s.attribution)} if s.attribution else {}),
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
        out["frontend"] = frontend = {
            "given_waypoints": s.waypoints is not None,
            "given_corridors": s.corridors is not None,
            "safety_radius": front.safety_radius,
            "route_radius": front.route_radius,
            "margin": s.planner.margin,  # as given (null: the default, asvtraj.world.margins)
            "discretisation_allowance": DISCRETISATION_ALLOWANCE,
            "route": front.route.tolist(),
            "route_length": float(np.linalg.norm(np.diff(front.route, axis=0), axis=1).sum()),
            "junctions": front.junctions.tolist(),  # as the front-end placed them
            # Straight legs out of / into a berth (asvtraj.frontend.berth); None: not needed.
            "departure": None if front.departure is None else front.departure.as_dict(),
            "arrival": None if front.arrival is None else front.arrival.as_dict(),
        }
        if front.rrt is not None:
            r = front.rrt
            frontend.update({
                "planner": s.planner.variant, "iterations": r.iterations, "stopped": r.stopped,
                "iteration_cap": r.cap, "step": r.step, "rrt_cost": r.cost,
                "first_solution_iteration": r.first_solution_iteration,
                "tree_nodes": int(len(r.nodes)), "edge_checks": r.edge_checks,
                "gamma": r.gamma, "sampling": r.sampling, "fallback": front.fallback})
        if front.margins is not None:
            kept = result.margin_kept
            frontend["margins"] = {
                **front.margins.as_dict(),
                "kept_along_trajectory": None if kept is None else kept.as_dict(),
                "summary": margin_line(result)}
        out["segments"] = [seg.as_dict() for seg in front.segments]
    if result.problem is not None:
        p = result.problem
        out["objective_function"] = {
            "name": p.objective, "formulation": p.formulation, "time_term": p.time_term,
            "time_weight": p.weight, "value": None if back is None else back.cost,
            "thrust_reserve": p.thrust_reserve, "thrust_bounds": list(p.thrust_bounds),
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
    if s.traffic or s.traffic_sources:
        out.update(_traffic(result))
    elif s.departure is not None:  # when t = 0 is, for the exports' times
        out["departure"] = s.departure
    if s.colregs.fairways:
        colregs = cast("dict[str, object]", out.setdefault("colregs", {"rules": s.colregs.rules}))
        colregs["fairways"] = [p.as_dict() for p in result.fairways] if result.fairways else \
            [{**f.as_dict(), "verdict": "no plan to judge", **(
                {"frontend": n.as_dict()} if (n := _note(result, f.name)) else {})}
             for f in s.colregs.fairways]
    if s.charts is not None:
        out["charts"] = dict(s.charts)
    if result.quality is not None:
        out["quality"] = result.quality.as_dict()
    if result.experiment is not None:
        out["experiment"] = result.experiment.as_dict()
    if ver is not None:
        out["verification"] = ver.as_dict()
    timings = out.pop("timings")
    out = cast("dict[str, object]", _clean(out))  # a dict stays a dict
    out["timings"] = timings
    return {k: out[k] for k in _ORDER(out)}


def _note(result: PlanResult, name: str) -> RouteNote | None:
    """What the front-end did for the fairway ``name`` (None: nothing, or no front-end)."""
    notes = () if result.front is None else result.front.fairways
    return next((n for n in notes if n.fairway == name), None)


def _traffic(result: PlanResult) -> dict[str, object]:
    """``min_traffic_clearance``, ``traffic`` and ``colregs`` (docs/formats.md):
    measured on the plan when there is one; the predicted tracks and encounters otherwise."""
    s, front = result.scenario, result.front
    plan = None if front is None else front.traffic
    t_end = result.verification.total_time if result.verification is not None else 60.0
    if result.traffic is not None:
        records = summary_records(result.traffic, t_end)
    else:
        kinds = {} if plan is None else {e.name: e for e in plan.encounters}
        domains = {} if plan is None else dict(zip((v.name for v in s.traffic), plan.domains,
                                                   strict=False))
        records = {"min_traffic_clearance": None, "colregs_broken": [], "traffic": [
            vessel_record(v, t_end, kinds[v.name].kind if v.name in kinds else None,
                          domains.get(v.name)) for v in s.traffic]}
    broken = records.pop("colregs_broken")
    return {**records, "colregs": {
        "rules": s.colregs.rules,
        # the least kept from any vessel (each vessel's own: traffic[i].safety_distance)
        "safety_distance": s.colregs.distance(s.vessel.length) if plan is None or
        not plan.domains else plan.safety_distance,
        "safety_distance_given": s.colregs.safety_distance is not None,
        "domains": "auto" if s.colregs.auto else "round",
        "broken": broken, "note": None if plan is None else plan.note,
        "frontend": None if plan is None else plan.as_dict()},
        "departure": s.departure, "traffic_from": list(s.traffic_sources)}


def _ORDER(out: dict[str, object]) -> list[str]:  # noqa: N802
    """The contract's keys first, in its order, then ours."""
    first = ["scenario", "objective", "status", "model", "vessel", "waypoints", "corridors",
             "segment_times", "total_time", "path_length", "avg_speed",
             "min_obstacle_distance", "min_hull_clearance", "avg_control_input", "timings"]
    if "min_traffic_clearance" in out:
        first.insert(first.index("avg_control_input") + 1, "min_traffic_clearance")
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

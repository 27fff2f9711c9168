"""What the command line prints: a scenario described (``validate``), the table of a plan's
objectives, and the lines on margins, simulated runs and failures. Text only: the CLI decides
where it goes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, cast

from asvtraj.check.fairways import fairway_line
from asvtraj.errors import Status
from asvtraj.pipeline import PlanResult
from asvtraj.scenario.paths import tidy
from asvtraj.scenario.records import Fairway, Scenario, TrafficVessel
from asvtraj.scenario.tracks import STILL_SPEED, positions
from asvtraj.simulate.replans import replan_summary
from asvtraj.traffic.encounters import Encounter
from asvtraj.traffic.fairways import FairwayFrame

OBSTACLES_LISTED = 10  # validate lists this many obstacles, then a count of the rest


def describe(s: Scenario, path: Path | str,
             encounters: tuple[str, Sequence[Encounter]] | None = None) -> str:
    """The scenario as ``asvtraj validate`` shows it: area, vessel, ends, obstacles, limits,
    objective and how the front-end will run; with ``encounters`` (what own ship's route
    was, and each vessel's encounter on it), the encounter each vessel is."""
    v, lim, pl = s.vessel, s.limits, s.planner
    lines = [
        f"scenario {s.name!r} ({path})",
        f"  area      x [{s.area.x_min:g}, {s.area.x_max:g}] m, y [{s.area.y_min:g}, "
        f"{s.area.y_max:g}] m",
        f"  vessel    {v.name}: {v.mass:g} kg, Iz {v.inertia_z:g} kg m^2, hull {v.length:g} x "
        f"{v.width:g} m, b {v.half_beam_b:g} m, thrust [{v.thrust_min:g}, {v.thrust_max:g}] N "
        "per thruster",
        f"            damping {_triple(v.damping)} linear, {_triple(v.quadratic_damping)} "
        f"quadratic; full thrust holds {v.steady_surge_max:.2f} m/s and "
        f"{math.degrees(v.steady_yaw_rate_max):.1f} deg/s",
        f"            plans cruise at {s.optimizer.cruise(v):.2f} m/s and keep "
        f"{s.optimizer.reserve:.0%} of each thruster's range for the controller",
        f"  start     ({s.start.x:g}, {s.start.y:g}) heading {math.degrees(s.start.heading):g} "
        "deg, at rest",
        f"  goal      ({s.goal.x:g}, {s.goal.y:g}) heading {math.degrees(s.goal.heading):g} "
        "deg, at rest",
        f"  obstacles {len(s.obstacles)}",
    ]
    shown = s.obstacles[:OBSTACLES_LISTED]
    lines += [f"    [{i}] {o.describe()}" for i, o in enumerate(shown)]
    if len(s.obstacles) > len(shown):
        lines.append(f"    ... and {len(s.obstacles) - len(shown)} more")
    lines += [
        f"  limits    u [{lim.surge[0]:g}, {lim.surge[1]:g}] m/s, v [{lim.sway[0]:g}, "
        f"{lim.sway[1]:g}] m/s, r [{math.degrees(lim.yaw_rate[0]):g}, "
        f"{math.degrees(lim.yaw_rate[1]):g}] deg/s, T {lim.segment_time_max:g} s",
        f"  objective {s.objective}, mode {s.optimizer.mode}, model {s.optimizer.model}, "
        f"{s.optimizer.intervals} intervals per segment",
    ]
    if s.waypoints is not None:
        pts = ", ".join(f"({x:g}, {y:g})" for x, y in s.waypoints)
        lines.append(f"  waypoints given: {pts} (the front-end is skipped)")
    else:
        runs = "until its cost settles" if pl.iterations is None else \
            f"{pl.iterations} iterations"
        margin = "the default margin where the water allows" if pl.margin is None else \
            f"margin {pl.margin:g} m"
        lines.append(f"  planner   {pl.variant}, seed {pl.seed}, {runs}, {margin}")
    if s.corridors is not None:
        lines.append(f"  corridors given: {len(s.corridors)}")
    lines += _surroundings(s, encounters)
    return "\n".join(lines)


def _vector(east: float, north: float, unit: str) -> str:
    size = math.hypot(east, north)
    towards = math.degrees(math.atan2(north, east)) % 360.0
    return f"{size:g} {unit} towards {towards:g} deg (from +x, anticlockwise)"


def _surroundings(s: Scenario, encounters: tuple[str, Sequence[Encounter]] | None = None
                  ) -> list[str]:
    """Where the plan is and what it sails in: the origin, the current, the wind and the
    other vessels."""
    lines = []
    if s.origin is not None:
        lat, lon = s.origin.lat, s.origin.lon
        lines.append(f"  origin    {abs(lat):.7f} {'N' if lat >= 0 else 'S'}, "
                     f"{abs(lon):.7f} {'E' if lon >= 0 else 'W'}: x east and y north of it, "
                     "metres")
    env = s.environment
    lines.append("  current   " + (_vector(*env.current, "m/s") + ", planned for"
                                   if any(env.current) else "none"))
    lines.append("  wind      " + (_vector(*env.wind, "N") + ", planned for"
                                   if any(env.wind) else "none"))
    lines.append(f"  traffic   {len(s.traffic)} vessels" if s.traffic else "  traffic   none")
    found = {} if encounters is None else {e.name: e for e in encounters[1]}
    for v in s.traffic[:OBSTACLES_LISTED]:
        lines.append(f"    {v.name}: {v.length:g} x {v.width:g} m, {_motion(v)} ({v.source})")
        if v.name in found:
            assert encounters is not None  # found in them
            e = found[v.name]
            rule_9 = "" if e.fairway is None else (
                f"; Rule 9(b): larger and in fairway {e.fairway!r}, own ship gives way "
                f"({e.kind_by_rules} by Rules 13-17)")
            lines.append(f"      encounter {e.kind} ({encounters[0]}, at t = 0){rule_9}")
    if s.traffic and encounters is None:
        lines.append("    encounters: judged on the planned route (the straight line to the "
                     "goal is blocked)")
    if len(s.traffic) > OBSTACLES_LISTED:
        lines.append(f"    ... and {len(s.traffic) - OBSTACLES_LISTED} more")
    if s.charts is not None:
        record = s.charts
        files = cast("list[dict[str, str]]", record["files"])  # summary.json's charts record
        names = ", ".join(Path(f["file"]).name for f in files)
        lines.append(f"  charts    {names}: {record['obstacle_polygons']} obstacle polygons; "
                     f"{record['rule']}")
    for f in s.colregs.fairways:
        lines.append(f"  fairway   {f.name}: {fairway_words(f)}")
    if s.traffic:
        c = s.colregs
        kept = f"safety distance {c.distance(s.vessel.length):g} m hull to hull" \
            if not c.auto else (f"each vessel's domain (colregs.safety_distance: auto), at "
                                f"least {c.distance(s.vessel.length):g} m hull to hull")
        lines.append(f"  colregs   {'rules kept' if c.rules else 'safety alone'}, {kept}")
    return lines


def fairway_words(f: Fairway) -> str:
    """A fairway as ``validate`` describes it: its size, axis and what own ship keeps in it."""
    shape = FairwayFrame.of(f)
    x0, y0, x1, y1 = shape.shape.bounds
    axis = math.degrees(f.axis)
    return (f"{len(f.polygon)} vertices in x [{x0:.1f}, {x1:.1f}], y [{y0:.1f}, {y1:.1f}] m, "
            f"{shape.shape.area:.0f} m^2 ({f.source}); axis {axis:.0f} deg "
            f"({'given' if f.axis_given else 'its long axis'})"
            + (", one-way" if f.one_way else "") + ": own ship keeps to its starboard side "
            "along it, crosses it square and keeps out of the way of larger vessels in it "
            "(Rule 9)")


def _motion(v: TrafficVessel) -> str:
    """How a vessel moves: its speed and course at constant velocity (two knots), else its
    track's knots and times."""
    (t0, x0, y0), (t1, x1, y1) = v.track[0], v.track[1]
    if len(v.track) > 2:
        return (f"on a track of {len(v.track)} points from ({x0:.1f}, {y0:.1f}) at t = "
                f"{t0:g} s to t = {v.track[-1][0]:g} s")
    speed = math.hypot(x1 - x0, y1 - y0) / (t1 - t0)
    heading = math.atan2(y1 - y0, x1 - x0) if speed >= STILL_SPEED else v.heading
    x, y = positions(v, [0.0])[0]
    return (f"at ({x:.1f}, {y:.1f}) at t = 0, {speed:.2f} m/s heading "
            f"{math.degrees(heading):.0f} deg" + (" (still)" if speed < STILL_SPEED else
                                                   ", constant velocity"))


def _triple(values: tuple[float, float, float]) -> str:
    return "(" + ", ".join(f"{x:g}" for x in values) + ")"


def fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def headline_table(results: Sequence[PlanResult], out: Path | None = None) -> str:
    """The short table `plan` prints at the end: the figures of each objective, its status
    word, and where its files went."""
    rows = [("objective", "status", "total s", "avg m/s", "min obst m", "min hull m",
             "avg ctrl N", "segments", "solve s", "folder")]
    for r in results:
        v = r.verification
        folder = "-" if out is None else str(tidy(Path(out) / r.scenario.name / r.objective))
        rows.append((r.objective, str(r.status), fmt(None if v is None else v.total_time, 2),
                     fmt(None if v is None else v.avg_speed, 4),
                     fmt(None if v is None else v.min_obstacle_distance),
                     fmt(None if v is None else v.min_hull_clearance),
                     fmt(None if v is None else v.avg_control_input, 2),
                     "-" if r.trajectory is None else str(len(r.trajectory.segments)),
                     fmt(r.timings.get("solve_s")), folder))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
                     for row in rows)


def sailed_lines(r: PlanResult) -> list[str]:
    """How a simulated plan was sailed: closed loop, open loop, and the trials."""
    if r.experiment is None:
        return []
    c, o = r.experiment.closed.metrics, r.experiment.open.metrics
    lines = [f"{r.objective}: sailed on the {r.experiment.boat.name} model: closed loop max "
             f"cross-track {c.max_cross_track:.3f} m, final error "
             f"{c.final_position_error:.3f} m, "
             f"{'COLLIDED' if c.collided else 'hull clear'}; open-loop replay max "
             f"cross-track {o.max_cross_track:.3f} m, along-track "
             f"{o.max_along_track_error:.3f} m, final error "
             f"{o.final_position_error:.3f} m"]
    if r.experiment.replans is not None:
        p: dict[str, Any] = replan_summary(r.experiment.replans)
        timing = "" if not p["count"] else (
            f": median {fmt(p['median_s'])} s, p95 {fmt(p['p95_s'])} s, max "
            f"{fmt(p['max_s'])} s")
        failed = "" if not p["failed"] else (
            f"; no safe plan {p['failed']} times (from t = {p['failed_at_s'][0]:.1f} s: "
            "slowed to a stop turning to starboard)")
        lines.append(f"{r.objective}: re-planned {p['count']} times as the vessels were "
                     f"observed{timing}; {p['switched_sides']} passing sides switched{failed}")
    t = r.experiment.trials
    if t is not None:
        d: dict[str, Any] = t.as_dict()  # summary.json's trials record, read by key
        cross, hull = d["max_cross_track_m"], d["min_hull_clearance_m"]
        clear = "no obstacles" if hull["min"] is None else \
            f"least hull clearance {fmt(hull['min'])} m"
        vessels = "" if t.within_safety_distance is None else (
            f"; {t.within_safety_distance} within the safety distance of a vessel, least "
            f"{fmt(d['min_traffic_clearance_m']['min'])} m")
        lines.append(f"{r.objective}: {d['runs']} trials (seed {t.seed}): {d['collided']} "
                     f"collided; max cross-track p50 {fmt(cross['p50'])} m, p95 "
                     f"{fmt(cross['p95'])} m, max {fmt(cross['max'])} m; {clear}{vessels}")
    return lines


def failure_line(r: PlanResult) -> str:
    """Why an objective failed, for stderr."""
    where = f" (segment {r.failed_segment})" if r.failed_segment else ""
    what = "unsafe" if r.status is Status.UNSAFE_IN_SIMULATION else "planning failed"
    return f"{what} for {r.objective}{where}: {r.status}: {r.reason}"


def mode_line(r: PlanResult) -> str | None:
    """One line when the back-end answered otherwise than asked (a fallback), else None."""
    if not r.fallback:
        return None
    asked = r.mode_requested or r.mode
    if asked != r.mode:
        return f"{asked} mode was asked for, the answer is {r.mode}: {r.fallback}"
    return f"{r.mode} mode, with a fallback: {r.fallback}"


def traffic_line(r: PlanResult) -> str | None:
    """One line on the other vessels: the least hull-to-hull clearance, to which vessel
    and when, the COLREGs kept or broken, and the vessels for which the action was not
    readily apparent (Rule 8) (None: no traffic, or no plan)."""
    t = r.traffic
    if t is None or not t.passages:
        return None
    near = min(t.passages, key=lambda p: p.clearance)
    rules = "COLREGs not planned for (colregs.rules: false)" \
        if not r.scenario.colregs.rules else \
        ("COLREGs broken: " + "; ".join(t.broken) if t.broken else "COLREGs kept")
    note = r.front.traffic.note if r.front and r.front.traffic else None
    small = ", ".join(f"{p.vessel.name} ({p.verdict.course_change_deg:.0f} deg, speed "
                      f"{p.verdict.speed_change:+.0%}"
                      + (f": {p.action.note}" if p.action and p.action.note else "") + ")"
                      for p in t.not_apparent)
    seen = (f"; Rule 8: the action is not readily apparent (30 deg or half speed) to "
            f"{small}") if small and r.scenario.colregs.rules else ""
    return (f"traffic: {len(t.passages)} vessels, least clearance {near.clearance:.2f} m "
            f"(safety distance {near.safety_distance:.2f} m) to {near.vessel.name} at "
            f"t = {near.clearance_time:.1f} s; {rules}" + (f" ({note})" if note else "")
            + seen)


def fairways_line(r: PlanResult) -> str | None:
    """One line on the plan in the fairways (Rule 9; None: none, or no plan)."""
    return fairway_line(r.fairways)


def margin_line(r: PlanResult) -> str | None:
    """One line on the margin this plan keeps (None: no margin was wanted)."""
    m = None if r.front is None else r.front.margins
    if m is None or not (m.wanted or m.dropped):
        return None
    k = r.margin_kept
    if m.dropped or k is None:
        return m.describe()
    if k.where is None or k.near is None:
        return f"margin {m.wanted:.2f} m kept along the whole trajectory"
    return (f"margin {m.wanted:.2f} m kept except near ({k.near[0]:.1f}, {k.near[1]:.1f}): "
            f"{k.least:.2f} m from {k.where}, {k.because}")

"""``asvtraj plan``, ``simulate`` and ``export``: one scenario planned (and sailed) through
:mod:`asvtraj.api`, its files written, its mission files exported."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import typer

from asvtraj.cli.shell import (
    DETAIL_CHOICES,
    MODE_CHOICES,
    OBJECTIVE_CHOICES,
    AnimateOpt,
    DebugOpt,
    DetailOpt,
    DtOpt,
    ExportOpt,
    FiguresOpt,
    HoldOpt,
    IterationsOpt,
    MissionToleranceOpt,
    ModeOpt,
    ObjectiveOpt,
    OutOpt,
    ScenarioArg,
    SeedOpt,
    TimeBudgetOpt,
    WorkersOpt,
    app,
    choice,
    err,
    guard,
    notes,
)
from asvtraj.errors import EXIT_PLANNING_FAILED


@dataclass(frozen=True, kw_only=True)
class _Run:
    """What `plan` and `simulate` were asked, beyond the scenario."""

    objective: str | None
    out: Path
    seed: int | None
    mode: str | None
    figures: bool
    simulate: bool
    iterations: int | None
    time_budget: float | None
    workers: int | None
    trials: int = 0
    exports: str | None = None
    dt: float | None = None
    hold: float = 0.0
    detail: str = "auto"
    animate: bool = False
    mission_tolerance: float | None = None
    replan: bool = False
    replan_every: float = 1.0


@app.command()
def plan(
    ctx: typer.Context,
    scenario: ScenarioArg,
    objective: ObjectiveOpt = None,
    out: OutOpt = Path("results"),
    seed: SeedOpt = None,
    mode: ModeOpt = None,
    figures: FiguresOpt = True,
    figure_detail: DetailOpt = "auto",
    simulate: Annotated[bool, typer.Option(
        "--simulate", help="Also sail the plan on the simulated boat (see `simulate`).")] = False,
    iterations: IterationsOpt = None,
    time_budget: TimeBudgetOpt = None,
    workers: WorkersOpt = None,
    export: ExportOpt = None,
    dt: DtOpt = None,
    hold: HoldOpt = 0.0,
    mission_tolerance: MissionToleranceOpt = None,
    animate: AnimateOpt = False,
    debug: DebugOpt = False,
) -> None:
    """Plan one scenario and write DIR/<name>/<objective>/ (trajectory.csv, summary.json,
    map.png, states.png; with --export, the mission files; with --animate, animation.gif)."""
    _run_plan(ctx, scenario, _Run(
        objective=objective, out=out, seed=seed, mode=mode, figures=figures, simulate=simulate,
        iterations=iterations, time_budget=time_budget, workers=workers, exports=export, dt=dt,
        hold=hold, detail=figure_detail, animate=animate, mission_tolerance=mission_tolerance),
        debug)


@app.command(name="simulate")
def simulate_command(
    ctx: typer.Context,
    scenario: ScenarioArg,
    objective: ObjectiveOpt = None,
    out: OutOpt = Path("results"),
    seed: SeedOpt = None,
    mode: ModeOpt = None,
    figures: FiguresOpt = True,
    figure_detail: DetailOpt = "auto",
    iterations: IterationsOpt = None,
    time_budget: TimeBudgetOpt = None,
    workers: WorkersOpt = None,
    trials: Annotated[int, typer.Option(
        min=0, metavar="N", help="Also sail each plan N times with what the planner did not "
                                 "know (a current up to 0.2 m/s, gusts, mass and damping "
                                 "spread, start error), seeded by --seed.")] = 0,
    replan: Annotated[bool, typer.Option(
        "--replan", help="Sail closed loop re-planning from the boat's state as the other "
                         "vessels are observed (AIS-like noise and latency): every "
                         "--replan-every seconds and at once when a vessel strays from its "
                         "prediction or appears; with --trials, the vessels also manoeuvre. "
                         "Adds replans.csv.")] = False,
    replan_every: Annotated[float, typer.Option(
        "--replan-every", min=0.1, metavar="S",
        help="Seconds between re-plans (with --replan).")] = 1.0,
    export: ExportOpt = None,
    dt: DtOpt = None,
    hold: HoldOpt = 0.0,
    mission_tolerance: MissionToleranceOpt = None,
    animate: AnimateOpt = False,
    debug: DebugOpt = False,
) -> None:
    """Plan, then sail the plan on a richer simulated boat (added mass, thruster lag, the
    scenario's `environment:` current and wind) with a tracking controller, and replay its
    thrusts open loop. Adds experiment.csv, open_loop.csv, tracking.png and an `experiment`
    block in summary.json to the plan's files; with --trials, trials.csv and trials.png.
    A sailed run that touches an obstacle or leaves the area ends unsafe_in_simulation
    (exit 1)."""
    _run_plan(ctx, scenario, _Run(
        objective=objective, out=out, seed=seed, mode=mode, figures=figures, simulate=True,
        iterations=iterations, time_budget=time_budget, workers=workers, trials=trials,
        exports=export, dt=dt, hold=hold, detail=figure_detail, animate=animate,
        mission_tolerance=mission_tolerance, replan=replan, replan_every=replan_every), debug)


@app.command(name="export")
def export_command(
    ctx: typer.Context,
    run_dir: Annotated[Path, typer.Argument(
        metavar="RUN_DIR", show_default=False,
        help="An objective's folder (DIR/<scenario>/<objective>), or a scenario's folder: "
             "each of its objectives that has a trajectory.")],
    formats: Annotated[str | None, typer.Option(
        "--format", metavar="FORMATS", show_default=False,
        help="FORMAT[,FORMAT...]: ardupilot, qgc, gpx, geojson (these need the scenario's "
             "origin), ros2, moos, or all. Default: every format the run allows (without an "
             "origin, ros2 and moos; the skipped ones are named).")] = None,
    dt: DtOpt = None,
    hold: HoldOpt = 0.0,
    mission_tolerance: MissionToleranceOpt = None,
    departure: Annotated[str | None, typer.Option(
        metavar="TIME", show_default=False,
        help="ISO 8601 UTC time of the start, for the times in route.gpx, "
             "trajectory.geojson and path.yaml. Default: the scenario's departure (kept in "
             "summary.json); without one, GPX counts from 1970-01-01T00:00:00Z and the "
             "others in seconds from the start.")] = None,
    debug: DebugOpt = False,
) -> None:
    """Write a planned run's mission files for autopilots, ground stations and ROS (see
    --format) into its folder; exit 2 if the run has no trajectory or the format needs an
    origin it lacks."""
    with guard(ctx, debug):
        from asvtraj.output.exports.registry import allowed_formats, export_run, parse_formats
        from asvtraj.output.exports.runs import ExportError
        from asvtraj.scenario.paths import tidy

        chosen = None if formats is None else parse_formats(formats)
        folders = [run_dir] if (run_dir / "summary.json").is_file() else \
            sorted(p.parent for p in run_dir.glob("*/trajectory.csv"))
        if not folders:
            raise ExportError(f"{run_dir}: no run here; give the folder of an objective "
                              "(DIR/<scenario>/<objective>) that asvtraj plan wrote")
        for folder in folders:
            these, skipped = (chosen, ()) if chosen is not None else allowed_formats(folder)
            if skipped:
                err(f"note: {folder}: skipped {', '.join(skipped)}: the scenario has no "
                    "origin (add origin: {lat: .., lon: ..} to export them)")
            for path in export_run(folder, these, dt, hold, departure, mission_tolerance):
                typer.echo(f"wrote {tidy(path)}")


# What the worker processes of `plan --objective both` import before they fork: all they run.
PLAN_PRELOAD = ["asvtraj.pipeline", "asvtraj.output.run_files", "asvtraj.output.exports.registry"]


def _run_plan(ctx: typer.Context, scenario: Path, run: _Run, debug: bool) -> None:
    choice(run.objective, OBJECTIVE_CHOICES, "--objective")
    choice(run.mode, MODE_CHOICES, "--mode")
    choice(run.detail, DETAIL_CHOICES, "--figure-detail")
    from asvtraj.workers import cores, pool, start_early

    # Both objectives, with a core each: each is solved, checked and written (figures and
    # all) on a worker of its own, whose fork server imports on the other core meanwhile.
    parallel = run.objective == "both" and run.workers != 1 and cores() > 1
    if parallel:
        start_early(PLAN_PRELOAD)
    with guard(ctx, debug), pool(2, PLAN_PRELOAD) if parallel else \
            contextlib.nullcontext() as executor:
        from asvtraj import api
        from asvtraj.output.console import (
            failure_line,
            fairways_line,
            headline_table,
            margin_line,
            mode_line,
            sailed_lines,
            traffic_line,
        )
        from asvtraj.output.exports.registry import parse_formats, require_origin

        formats = () if run.exports is None else parse_formats(run.exports)
        s = api.load(scenario)
        notes(s)
        require_origin(formats, s.origin is not None, str(scenario))
        planned = api.plan(s, run.objective, seed=run.seed, mode=run.mode,
                           iterations=run.iterations, time_budget_s=run.time_budget,
                           simulate=run.simulate, trials=run.trials, workers=run.workers,
                           executor=executor,
                           replan=api.ReplanSettings(every_s=run.replan_every)
                           if run.replan else False)
        api.write_run(planned, run.out, figures=run.figures, exports=formats, dt=run.dt,
                      hold_s=run.hold, figure_detail=run.detail, animate=run.animate,
                      progress=run.animate, executor=executor,
                      mission_tolerance=run.mission_tolerance)
        results = [r.run for r in (planned.values() if isinstance(planned, dict)
                                    else [planned])]
        typer.echo(headline_table(results, run.out))
        for r in results:
            for line in (margin_line(r) if r.ok else None, mode_line(r), traffic_line(r),
                         fairways_line(r)):
                if line:
                    typer.echo(f"{r.objective}: {line}")
        for r in results:
            for line in sailed_lines(r):
                typer.echo(line)
        failed = [r for r in results if not r.ok]
        for r in failed:
            err(failure_line(r))
        if failed:
            raise typer.Exit(EXIT_PLANNING_FAILED)



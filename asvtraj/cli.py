"""The ``asvtraj`` command line: a thin Typer shell over the pipeline.

Each command parses its options, calls the library, and maps the two error types to exit
statuses: :class:`~asvtraj.errors.ScenarioError` -> 2, :class:`~asvtraj.errors.PlanningFailed`
-> 1. Messages go to stderr without a traceback unless ``--debug`` is given.
"""

from __future__ import annotations

import contextlib
import functools
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from importlib.metadata import version as _dist_version
from pathlib import Path
from typing import Annotated

import typer
import typer.core

from asvtraj.errors import (
    EXIT_BAD_INPUT,
    EXIT_PLANNING_FAILED,
    PlanningFailed,
    ScenarioError,
    Status,
    UsageError,
)

# Typer prints each argument's Python type beside its metavar ("SCENARIO.yaml <path>",
# "<list[Path]>"); the metavars here say what to give, so the help shows them alone.
typer.core.TyperArgument.display_type_rich = lambda self, ctx: None

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    help="Collision-free trajectory planning for twin-thruster autonomous surface vehicles.",
)

EXIT_INTERNAL = 3


def _version() -> str:
    try:
        return _dist_version("asvtraj")
    except Exception:  # pragma: no cover - running from a source tree without install
        from asvtraj import __version__

        return __version__


def _show_version(value: bool) -> None:
    if value:
        typer.echo(f"asvtraj {_version()}")
        raise typer.Exit()


@app.callback()
def main(
    ctx: typer.Context,
    version: Annotated[bool, typer.Option("--version", callback=_show_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks for errors.")] = False,
) -> None:
    """Plan, check and compare ASV trajectories. Exit status: 0 ok, 1 no feasible
    trajectory, 2 bad input."""
    ctx.obj = {"debug": debug}


def _err(text: str) -> None:
    typer.echo(text, err=True)


@contextmanager
def _guard(ctx: typer.Context, debug: bool = False) -> Iterator[None]:
    """Turn our exceptions into exit statuses; hide tracebacks unless --debug (given before
    the command or after it)."""
    debug = debug or bool((ctx.obj or {}).get("debug"))
    try:
        yield
    except typer.Exit:
        raise
    except ScenarioError as exc:
        if debug:
            raise
        _err(f"error: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except PlanningFailed as exc:
        if debug:
            raise
        _err(f"planning failed: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except UsageError as exc:
        if debug:
            raise
        _err(f"error: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except KeyboardInterrupt:
        _err("interrupted; nothing was written")
        raise typer.Exit(130) from None
    except Exception as exc:
        if debug:
            raise
        _err(f"internal error: {type(exc).__name__}: {exc}\n"
             "This is a bug in asvtraj; run again with --debug for the traceback and report it.")
        raise typer.Exit(EXIT_INTERNAL) from None


ScenarioArg = Annotated[Path, typer.Argument(help="Scenario file (YAML).", show_default=False,
                                             metavar="SCENARIO.yaml")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks for errors.")]


def _notes(scenario) -> None:
    for note in scenario.notes:
        _err(f"warning: {scenario.source}: {note}")


def _describe(path: Path) -> str:
    from asvtraj.loader import load_scenario
    from asvtraj.world import build_world, check_endpoints

    s = load_scenario(path)
    _notes(s)
    check_endpoints(s, build_world(s))
    v, lim, pl = s.vessel, s.limits, s.planner
    lines = [
        f"scenario {s.name!r} ({path})",
        f"  area      x [{s.area.x_min:g}, {s.area.x_max:g}] m, y [{s.area.y_min:g}, "
        f"{s.area.y_max:g}] m",
        f"  vessel    {v.name}: {v.mass:g} kg, Iz {v.inertia_z:g} kg m^2, hull {v.length:g} x "
        f"{v.width:g} m, b {v.half_beam_b:g} m, thrust [{v.thrust_min:g}, {v.thrust_max:g}] N "
        "per thruster",
        f"  start     ({s.start.x:g}, {s.start.y:g}) heading {math.degrees(s.start.heading):g} "
        "deg, at rest",
        f"  goal      ({s.goal.x:g}, {s.goal.y:g}) heading {math.degrees(s.goal.heading):g} "
        "deg, at rest",
        f"  obstacles {len(s.obstacles)}",
    ]
    shown = s.obstacles[:10]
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
    return "\n".join(lines)


@app.command()
def validate(ctx: typer.Context, scenario: ScenarioArg, debug: DebugOpt = False) -> None:
    """Check a scenario file and describe it; exit 2 with the reason if it is wrong."""
    with _guard(ctx, debug):
        typer.echo(_describe(scenario))
        typer.echo("ok")


OBJECTIVE_CHOICES = ("min_control", "min_acceleration", "both")
MODE_CHOICES = ("sequential", "joint")


def _choice(value: str | None, choices: tuple[str, ...], option: str) -> str | None:
    if value is not None and value not in choices:
        raise typer.BadParameter(f"{value!r} is not one of: {', '.join(choices)}",
                                 param_hint=option)
    return value


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def headline_table(results, out: Path | None = None) -> str:
    """The short table `plan` prints at the end: the figures of each objective, its status
    word, and where its files went."""
    rows = [("objective", "status", "total s", "avg m/s", "min obst m", "min hull m",
             "avg ctrl N", "segments", "solve s", "folder")]
    for r in results:
        v = r.verification
        folder = "-" if out is None else str(Path(out) / r.scenario.name / r.objective)
        rows.append((r.objective, str(r.status), _fmt(v and v.total_time, 2),
                     _fmt(v and v.avg_speed, 4), _fmt(v and v.min_obstacle_distance),
                     _fmt(v and v.min_hull_clearance), _fmt(v and v.avg_control_input, 2),
                     "-" if r.back is None else str(len(r.back.trajectory.segments)),
                     _fmt(r.timings.get("solve_s")), folder))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
                     for row in rows)


ObjectiveOpt = Annotated[str | None, typer.Option(
    metavar="OBJECTIVE", help="min_control, min_acceleration or both (default: the "
                              "scenario's).")]
OutOpt = Annotated[Path, typer.Option(metavar="DIR", help="Output folder.")]
SeedOpt = Annotated[int | None, typer.Option(min=0, metavar="N", help="RRT* seed (default: "
                                                                  "the scenario's).")]
ModeOpt = Annotated[str | None, typer.Option(
    metavar="MODE", help="joint (all segments at once) or sequential (the paper's "
                         "Algorithm 2); default: the scenario's.")]
FiguresOpt = Annotated[bool, typer.Option("--figures/--no-figures", help="Write the PNGs.")]
IterationsOpt = Annotated[int | None, typer.Option(
    min=1, metavar="N", help="RRT* iterations, exactly (default: until its cost settles).")]
TimeBudgetOpt = Annotated[float | None, typer.Option(
    "--time-budget", min=0.001, metavar="S",
    help="Stop the RRT* after S seconds (makes runs machine-dependent).")]
WorkersOpt = Annotated[int | None, typer.Option(
    min=1, metavar="N", help="Processes for the objectives (default: as many as pay).")]
ExportOpt = Annotated[str | None, typer.Option(
    "--export", metavar="FORMATS",
    help="Also write FORMAT[,FORMAT...] into each objective's folder: ardupilot "
         "(mission.waypoints), qgc (mission.plan), gpx (route.gpx), geojson "
         "(trajectory.geojson), ros2 (path.yaml), moos (moos.bhv), or all. The first four "
         "need the scenario's origin.")]
DtOpt = Annotated[float | None, typer.Option(
    "--dt", min=0.001, max=60.0, metavar="S",
    help="Also write trajectory_resampled.csv, the trajectory every S seconds.")]
HoldOpt = Annotated[float, typer.Option(
    "--hold", min=0.0, metavar="S", help="Hold S seconds at the goal (ardupilot, qgc).")]


@dataclass(frozen=True)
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


@app.command()
def plan(
    ctx: typer.Context,
    scenario: ScenarioArg,
    objective: ObjectiveOpt = None,
    out: OutOpt = Path("results"),
    seed: SeedOpt = None,
    mode: ModeOpt = None,
    figures: FiguresOpt = True,
    simulate: Annotated[bool, typer.Option(
        "--simulate", help="Also sail the plan on the simulated boat (see `simulate`).")] = False,
    iterations: IterationsOpt = None,
    time_budget: TimeBudgetOpt = None,
    workers: WorkersOpt = None,
    export: ExportOpt = None,
    dt: DtOpt = None,
    hold: HoldOpt = 0.0,
    debug: DebugOpt = False,
) -> None:
    """Plan one scenario and write DIR/<name>/<objective>/ (trajectory.csv, summary.json,
    map.png, states.png; with --export, the mission files)."""
    _run_plan(ctx, scenario, _Run(objective, out, seed, mode, figures, simulate, iterations,
                                  time_budget, workers, 0, export, dt, hold), debug)


@app.command(name="simulate")
def simulate_command(
    ctx: typer.Context,
    scenario: ScenarioArg,
    objective: ObjectiveOpt = None,
    out: OutOpt = Path("results"),
    seed: SeedOpt = None,
    mode: ModeOpt = None,
    figures: FiguresOpt = True,
    iterations: IterationsOpt = None,
    time_budget: TimeBudgetOpt = None,
    workers: WorkersOpt = None,
    trials: Annotated[int, typer.Option(
        min=0, metavar="N", help="Also sail each plan N times with what the planner did not "
                                 "know (a current up to 0.2 m/s, gusts, mass and damping "
                                 "spread, start error), seeded by --seed.")] = 0,
    export: ExportOpt = None,
    dt: DtOpt = None,
    hold: HoldOpt = 0.0,
    debug: DebugOpt = False,
) -> None:
    """Plan, then sail the plan on a richer simulated boat (added mass, thruster lag, the
    scenario's `environment:` current and wind) with a tracking controller, and replay its
    thrusts open loop. Adds experiment.csv, open_loop.csv, tracking.png and an `experiment`
    block in summary.json to the plan's files; with --trials, trials.csv and trials.png.
    A sailed run that touches an obstacle or leaves the area ends unsafe_in_simulation
    (exit 1)."""
    _run_plan(ctx, scenario, _Run(objective, out, seed, mode, figures, True, iterations,
                                  time_budget, workers, trials, export, dt, hold), debug)


@app.command(name="export")
def export_command(
    ctx: typer.Context,
    run_dir: Annotated[Path, typer.Argument(
        metavar="RUN_DIR", show_default=False,
        help="An objective's folder (DIR/<scenario>/<objective>), or a scenario's folder: "
             "each of its objectives that has a trajectory.")],
    formats: Annotated[str, typer.Option(
        "--format", metavar="FORMATS", show_default=False,
        help="FORMAT[,FORMAT...]: ardupilot, qgc, gpx, geojson (these need the scenario's "
             "origin), ros2, moos, or all.")] = "all",
    dt: DtOpt = None,
    hold: HoldOpt = 0.0,
    departure: Annotated[str, typer.Option(
        metavar="TIME", help="ISO 8601 UTC time of the start, for the GPX track's times.")] =
        "1970-01-01T00:00:00Z",
    debug: DebugOpt = False,
) -> None:
    """Write a planned run's mission files for autopilots, ground stations and ROS (see
    --format) into its folder; exit 2 if the run has no trajectory or the format needs an
    origin it lacks."""
    with _guard(ctx, debug):
        from asvtraj.exports import ExportError, export_run, parse_formats

        chosen = parse_formats(formats)
        folders = [run_dir] if (run_dir / "summary.json").is_file() else \
            sorted(p.parent for p in run_dir.glob("*/trajectory.csv"))
        if not folders:
            raise ExportError(f"{run_dir}: no run here; give the folder of an objective "
                              "(DIR/<scenario>/<objective>) that asvtraj plan wrote")
        for folder in folders:
            for path in export_run(folder, chosen, dt, hold, departure):
                typer.echo(f"wrote {path}")


# What the worker processes of `plan --objective both` import before they fork: all they run.
PLAN_PRELOAD = ["asvtraj.pipeline", "asvtraj.report", "asvtraj.exports"]


def _run_plan(ctx: typer.Context, scenario: Path, run: _Run, debug: bool) -> None:
    _choice(run.objective, OBJECTIVE_CHOICES, "--objective")
    _choice(run.mode, MODE_CHOICES, "--mode")
    from asvtraj.workers import cores, pool, start_early

    # Both objectives, with a core each: each is solved, checked and written (figures and
    # all) on a worker of its own, whose fork server imports on the other core meanwhile.
    parallel = run.objective == "both" and run.workers != 1 and cores() > 1
    if parallel:
        start_early(PLAN_PRELOAD)
    with _guard(ctx, debug), pool(2, PLAN_PRELOAD) if parallel else \
            contextlib.nullcontext() as executor:
        from asvtraj.exports import export_run, parse_formats, require_origin
        from asvtraj.loader import load_scenario
        from asvtraj.pipeline import plan as run_plan
        from asvtraj.pipeline import with_budget
        from asvtraj.report import write_run

        formats = () if run.exports is None else parse_formats(run.exports)
        s = with_budget(load_scenario(scenario), run.iterations, run.time_budget)
        _notes(s)
        require_origin(formats, s.origin is not None, str(scenario))
        objectives = ("min_control", "min_acceleration") if run.objective == "both" else \
            ((run.objective,) if run.objective else None)
        results = run_plan(s, objectives, seed=run.seed, mode=run.mode, simulate=run.simulate,
                           workers=run.workers, trials=run.trials, executor=executor)
        finish = functools.partial(export_run, formats=formats, dt=run.dt, hold_s=run.hold)
        writes = [(r, run.out, None, run.figures,
                   finish if r.ok and (formats or run.dt) else None) for r in results]
        if executor is not None:
            for future in [executor.submit(write_run, *w) for w in writes]:
                future.result()
        else:
            for w in writes:
                write_run(*w)
        typer.echo(headline_table(results, run.out))
        for r in results:
            line = r.margin_line() if r.ok else None
            if line:
                typer.echo(f"{r.objective}: {line}")
        for r in results:
            if r.experiment is not None:
                c, o = r.experiment.closed.metrics, r.experiment.open.metrics
                typer.echo(f"{r.objective}: sailed on the {r.experiment.boat.name} model: "
                           f"closed loop max cross-track {c['max_cross_track']:.3f} m, final "
                           f"error {c['final_position_error']:.3f} m, "
                           f"{'COLLIDED' if c['collided'] else 'hull clear'}; open-loop replay "
                           f"max cross-track {o['max_cross_track']:.3f} m, along-track "
                           f"{o['max_along_track_error']:.3f} m, final error "
                           f"{o['final_position_error']:.3f} m")
                t = r.experiment.trials
                if t is not None:
                    d = t.as_dict()
                    cross, hull = d["max_cross_track_m"], d["min_hull_clearance_m"]
                    typer.echo(f"{r.objective}: {d['runs']} trials (seed {t.seed}): "
                               f"{d['collided']} collided; max cross-track p50 "
                               f"{_fmt(cross['p50'])} m, p95 {_fmt(cross['p95'])} m, max "
                               f"{_fmt(cross['max'])} m; least hull clearance "
                               f"{_fmt(hull['min'])} m")
        failed = [r for r in results if not r.ok]
        for r in failed:
            where = f" (segment {r.failed_segment})" if r.failed_segment else ""
            what = "unsafe" if r.status is Status.UNSAFE_IN_SIMULATION else "planning failed"
            _err(f"{what} for {r.objective}{where}: {r.status}: {r.reason}")
        for r in results:
            if r.back is not None and r.back.fallback:
                _err(f"note: {r.objective}: {r.back.fallback}")
        if failed:
            raise typer.Exit(EXIT_PLANNING_FAILED)


@app.command()
def compare(
    ctx: typer.Context,
    scenarios: Annotated[list[Path] | None, typer.Argument(
        help="Scenario files; none: the paper's scenario and table.", show_default=False,
        metavar="SCENARIO.yaml")] = None,
    out: OutOpt = Path("results"),
    seeds: Annotated[int, typer.Option(min=1, metavar="N", help="Seeds per scenario (the "
                                       "scenario's seed, +1, +2, ...).")] = 1,
    workers: Annotated[int, typer.Option(min=1, metavar="N", help="Worker processes.")] = 1,
    objective: ObjectiveOpt = None,
    mode: ModeOpt = None,
    simulate: Annotated[bool, typer.Option(
        "--simulate", help="Also sail every plan on the simulated boat.")] = False,
    iterations: IterationsOpt = None,
    time_budget: TimeBudgetOpt = None,
    strict: Annotated[bool, typer.Option(help="Exit 1 if any run failed.")] = False,
    figures: FiguresOpt = True,
    executor: Annotated[str, typer.Option(
        metavar="EXECUTOR",
        help="process (a local pool of --workers) or dask (pip install 'asvtraj[dask]').")
    ] = "process",
    scheduler: Annotated[str | None, typer.Option(
        metavar="ADDRESS", help="Dask scheduler address (tcp://host:8786); none: a local Dask "
                                "cluster of --workers processes.")] = None,
    debug: DebugOpt = False,
) -> None:
    """Run scenarios x objectives x seeds and write comparison.csv / .md / .png; with no
    scenario, the paper's Table I beside ours. Exit 2 if a scenario file is invalid (after
    running the others); with --strict, exit 1 if a plan failed."""
    _choice(objective, OBJECTIVE_CHOICES, "--objective")
    _choice(mode, MODE_CHOICES, "--mode")
    _choice(executor, ("process", "dask"), "--executor")
    if scheduler is not None and executor != "dask":
        raise typer.BadParameter("needs --executor dask", param_hint="--scheduler")
    if executor == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise typer.BadParameter("needs the dask extra: pip install 'asvtraj[dask]'",
                                     param_hint="--executor") from None
    with _guard(ctx, debug):
        from rich.progress import Progress

        from asvtraj.compare import PAPER_ROWS, batch_jobs, paper_jobs, run_batch, write_table
        from asvtraj.scenario import OBJECTIVES

        options = {"iterations": iterations, "time_budget_s": time_budget,
                   "simulate": simulate}
        objectives = OBJECTIVES if objective in (None, "both") else (objective,)
        if scenarios:
            jobs, quoted, title = batch_jobs(scenarios, seeds, objectives, mode=mode,
                                             **options), (), \
                f"asvtraj comparison: {len(scenarios)} scenarios x {seeds} seeds"
        else:
            jobs, quoted, title = paper_jobs(), PAPER_ROWS, \
                "The paper's Table I (quoted) beside asvtraj"
        with Progress(transient=True) as bar:
            task = bar.add_task(f"{len(jobs)} runs", total=len(jobs))
            rows = run_batch(jobs, out, workers, figures=figures, executor=executor,
                             scheduler=scheduler,
                             progress=lambda done, total: bar.update(task, completed=done))
        write_table(rows, out, quoted, title)
        typer.echo((out / "comparison.md").read_text())
        failed = [r for r in rows if r.get("status") != Status.OK]
        typer.echo(f"{len(rows) - len(failed)} of {len(rows)} runs ok; wrote "
                   f"{out / 'comparison.csv'}, {out / 'comparison.md'}, {out / 'comparison.png'}")
        bad = sorted({r["scenario"] for r in rows if r.get("status") == Status.BAD_INPUT})
        if bad:
            for r in rows:
                if r.get("status") == Status.BAD_INPUT and r["objective"] == rows[0]["objective"]:
                    _err(f"error: {r['reason']}")
            raise typer.Exit(EXIT_BAD_INPUT)
        if failed and strict:
            raise typer.Exit(EXIT_PLANNING_FAILED)

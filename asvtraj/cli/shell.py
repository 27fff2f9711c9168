"""The command line's shell: the Typer app, its version and --debug, the mapping of our
exceptions to exit statuses, and the options the commands share.

:class:`~asvtraj.errors.ScenarioError` and :class:`~asvtraj.errors.UsageError` -> 2,
:class:`~asvtraj.errors.PlanningFailed` -> 1, a bug -> 3. Messages go to stderr without a
traceback unless ``--debug`` is given (before the command or after it).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import version as _dist_version
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
import typer.core

from asvtraj.errors import (
    PlanningFailed,
    ScenarioError,
    UsageError,
)

if TYPE_CHECKING:
    from asvtraj.scenario.records import Scenario

# Typer prints each argument's Python type beside its metavar ("SCENARIO.yaml <path>",
# "<list[Path]>"); the metavars here say what to give, so the help shows them alone.
typer.core.TyperArgument.display_type_rich = (  # type: ignore[method-assign]  # on purpose
    lambda self, ctx: None)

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


def err(text: str) -> None:
    typer.echo(text, err=True)


@contextmanager
def guard(ctx: typer.Context, debug: bool = False) -> Iterator[None]:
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
        err(f"error: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except PlanningFailed as exc:
        if debug:
            raise
        err(f"planning failed: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except UsageError as exc:
        if debug:
            raise
        err(f"error: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except KeyboardInterrupt:
        err("interrupted; nothing was written")
        raise typer.Exit(130) from None
    except BrokenPipeError:  # `asvtraj plan ... | head`: the reader stopped reading
        import os
        import sys

        # Point stdout at nothing, so that Python's own flush at exit raises nothing either,
        # and end as a process the pipe's signal stopped does (128 + SIGPIPE).
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        raise typer.Exit(141) from None
    except Exception as exc:
        if debug:
            raise
        err(f"internal error: {type(exc).__name__}: {exc}\n"
             "This is a bug in asvtraj; run again with --debug for the traceback and report it.")
        raise typer.Exit(EXIT_INTERNAL) from None


ScenarioArg = Annotated[Path, typer.Argument(help="Scenario file (YAML).", show_default=False,
                                             metavar="SCENARIO.yaml")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks for errors.")]


def notes(scenario: Scenario) -> None:
    for note in scenario.notes:
        err(f"warning: {scenario.source}: {note}")


OBJECTIVE_CHOICES = ("min_control", "min_acceleration", "both")
MODE_CHOICES = ("sequential", "joint")


def choice(value: str | None, choices: tuple[str, ...], option: str) -> str | None:
    if value is not None and value not in choices:
        raise typer.BadParameter(f"{value!r} is not one of: {', '.join(choices)}",
                                 param_hint=option)
    return value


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
DETAIL_CHOICES = ("auto", "full", "plan", "clean")
DetailOpt = Annotated[str, typer.Option(
    "--figure-detail", metavar="DETAIL",
    help="What map.png shows: full (the RRT* tree and path, corridors, trajectory), plan "
         "(no tree or path), clean (obstacles and trajectory only), or auto (full up to 40 "
         "segments, plan above).")]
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
MissionToleranceOpt = Annotated[float | None, typer.Option(
    "--mission-tolerance", min=0.001, metavar="M", show_default=False,
    help="The most (m) the straight legs of the ardupilot, qgc and moos missions (and GPX's "
         "route) may stray from the planned path, outside the 0.5 m acceptance circles; the "
         "fewest waypoints that keep it. Default: half what the plan keeps beyond the hull, "
         "0.5 x min(margin, least hull clearance), at least 2 % of the beam (0.15 m for the "
         "Kingfisher in open water).")]
HoldOpt = Annotated[float, typer.Option(
    "--hold", min=0.0, metavar="S", help="Hold S seconds at the goal (ardupilot, qgc).")]
AnimateOpt = Annotated[bool, typer.Option(
    "--animate", help="Also write animation.gif: the plan sailed in time over the map, every "
                      "other vessel moving with it (a progress bar while it renders).")]



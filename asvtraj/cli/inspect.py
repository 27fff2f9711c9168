"""``asvtraj validate``: check a scenario file and describe what a plan will use."""

from __future__ import annotations

from pathlib import Path

import typer

from asvtraj.cli.shell import DebugOpt, ScenarioArg, app, guard, notes


def _describe(path: Path) -> str:
    from asvtraj.api import load
    from asvtraj.frontend.timing import encounters_before_planning
    from asvtraj.output.console import describe
    from asvtraj.world.collision import build_world
    from asvtraj.world.space import check_endpoints

    s = load(path)
    notes(s)
    world = build_world(s)
    check_endpoints(s, world)
    return describe(s, path, encounters_before_planning(s, world))


@app.command()
def validate(ctx: typer.Context, scenario: ScenarioArg, debug: DebugOpt = False) -> None:
    """Check a scenario file and describe it; exit 2 with the reason if it is wrong."""
    with guard(ctx, debug):
        typer.echo(_describe(scenario))
        typer.echo("ok")



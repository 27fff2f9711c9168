"""``asvtraj compare``: batches of scenarios x objectives x seeds, and their tables."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Annotated

import typer

from asvtraj.cli.shell import (
    MODE_CHOICES,
    OBJECTIVE_CHOICES,
    DebugOpt,
    FiguresOpt,
    IterationsOpt,
    ModeOpt,
    ObjectiveOpt,
    OutOpt,
    TimeBudgetOpt,
    app,
    choice,
    err,
    guard,
)
from asvtraj.errors import EXIT_BAD_INPUT, EXIT_PLANNING_FAILED, Status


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
    choice(objective, OBJECTIVE_CHOICES, "--objective")
    choice(mode, MODE_CHOICES, "--mode")
    choice(executor, ("process", "dask"), "--executor")
    if scheduler is not None and executor != "dask":
        raise typer.BadParameter("needs --executor dask", param_hint="--scheduler")
    if executor == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise typer.BadParameter("needs the dask extra: pip install 'asvtraj[dask]'",
                                     param_hint="--executor") from None
    with guard(ctx, debug):
        from rich.progress import Progress

        from asvtraj.batch.compare import PAPER_ROWS, batch_jobs, paper_jobs, run_batch, write_table
        from asvtraj.scenario.records import OBJECTIVES

        options = {"iterations": iterations, "time_budget_s": time_budget,
                   "simulate": simulate}
        objectives = OBJECTIVES if objective in (None, "both") else (objective,)
        quoted: Sequence[dict[str, object]]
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
        bad = list(dict.fromkeys(str(r["reason"]) for r in rows
                                 if r.get("status") == Status.BAD_INPUT))
        if bad:
            for reason in bad:  # once a file, however many runs it had
                err(f"error: {reason}")
            raise typer.Exit(EXIT_BAD_INPUT)
        if failed and strict:
            raise typer.Exit(EXIT_PLANNING_FAILED)

"""The files a run writes (docs/formats.md): ``trajectory.csv``, ``summary.json``, ``map.png``,
``states.png`` in ``DIR/<scenario>/<objective>/``.

A run is written into a hidden temporary folder beside its final place and renamed into place
only when every file is complete, so an interrupted or failed write never leaves a
half-written folder. A failed objective gets a folder with ``summary.json`` (its status word
and reason), ``map.png`` when the front-end got that far or its search among traffic was
blocked (marking where), and, when a trajectory was found but
failed verification, ``rejected_trajectory.csv``: it never looks like a success, because it
has no ``trajectory.csv``.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import uuid
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.trajectory import Trajectory
from asvtraj.output.animation import progress_bar, write_animation
from asvtraj.output.maps import map_figure
from asvtraj.output.plots import states_figure, tracking_figure
from asvtraj.output.style import save
from asvtraj.output.summary import summary
from asvtraj.output.traffic_plots import traffic_figure
from asvtraj.output.trials_plots import trials_figure
from asvtraj.pipeline import PlanResult
from asvtraj.scenario.geo import LocalFrame
from asvtraj.simulate.replans import REPLANS_HEADER, ReplanRecord
from asvtraj.simulate.sailing import Run
from asvtraj.simulate.trials import Trials
from asvtraj.tolerances import PRINTED_ZERO

CSV_HEADER = ("segment", "t", "x", "y", "psi", "u", "v", "r", "u_dot", "v_dot", "r_dot",
              "tau_u", "tau_r", "F1", "F2")


GEO_COLUMNS = ("lat", "lon")  # appended when the scenario has an origin


def write_rows(rows: Sequence[Sequence[float]], path: Path,
               frame: LocalFrame | None = None) -> None:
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
            writer.writerow([int(row[0]), *(_number(v) for v in row[1:]), *geo])


def _number(value: float, digits: int = 10) -> str:
    """``value`` to ``digits`` significant digits, with 0 written as 0 (never -0 or
    3.67e-17)."""
    return "0" if abs(value) < PRINTED_ZERO else f"{value:.{digits}g}"


def csv_rows(trajectory: Trajectory) -> NDArray[np.float64]:
    """(n, 15) the columns of :data:`CSV_HEADER`, one row per collocation knot, in time
    order (junction knots in both segments): what trajectory.csv and the API's
    ``result.trajectory`` hold."""
    seg, t, x, F, xdot, tau = trajectory.knots()  # noqa: N806
    return np.column_stack([seg, t, x, xdot[:, 3:6], tau, F]).astype(float)


def write_csv(result: PlanResult, path: Path) -> None:
    """One row per collocation point, in time order; junction knots appear in both segments."""
    assert result.trajectory is not None
    write_rows(csv_rows(result.trajectory).tolist(), path, result.scenario.origin)


EXPERIMENT_HEADER = ("t", "x", "y", "psi", "u", "v", "r", "F1_cmd", "F2_cmd", "F1", "F2",
                     "x_ref", "y_ref", "psi_ref", "cross_track", "tracking_error",
                     "heading_error", "hull_clearance")


def write_experiment_csv(run: Run, path: Path) -> None:
    """A simulated run, one row per controller step (u, v over ground, in the body frame)."""
    hull = np.where(np.isfinite(run.hull_clearance), run.hull_clearance, np.nan)
    columns = np.column_stack([run.t, run.state, run.thrust_cmd, run.thrust, run.reference,
                               run.cross_track, run.tracking_error, run.heading_error, hull])
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(EXPERIMENT_HEADER)
        for row in columns:
            writer.writerow([_number(v, 8) if math.isfinite(v) else "" for v in row])


def write_replans_csv(records: Sequence[ReplanRecord], path: Path) -> None:
    """One row per re-plan of the closed loop (:data:`REPLANS_HEADER`)."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(REPLANS_HEADER), lineterminator="\n")
        writer.writeheader()
        for r in records:
            writer.writerow({k: (_number(v, 6) if isinstance(v, float) else v)
                             for k, v in r.row().items()})


def write_trials_csv(trials: Trials, path: Path) -> None:
    """One row per Monte-Carlo trial: what was drawn, and how the run went."""
    rows = [t.row for t in trials.runs]
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (_number(v, 8) if isinstance(v, float) else
                                 "" if v is None else v) for k, v in row.items()})


def write_run(result: PlanResult, out: Path, folder: str | None = None,
              figures: bool = True, finish: Callable[[Path], object] | None = None,
              summary_data: dict[str, object] | None = None, detail: str = "auto",
              animate: bool = False, progress: bool = False) -> Path:
    """Write one objective's folder, ``out/<folder or scenario name>/<objective>``,
    atomically; return its final path. ``figures=False`` skips the PNGs (the slowest part,
    for large batches); ``finish`` adds files (the exports) to the complete folder before it
    is moved into place; ``summary_data`` is :func:`~asvtraj.output.summary.summary`'s
    mapping when the caller has it already; ``detail`` is what ``map.png`` shows
    (:func:`~asvtraj.output.maps.map_figure`); ``animate`` adds ``animation.gif`` (with a
    progress bar on stderr when ``progress``)."""
    parent = Path(out) / (folder or result.scenario.name)
    final = parent / result.objective
    parent.mkdir(parents=True, exist_ok=True)
    tmp = parent / f".{result.objective}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        if result.back is not None:
            # A trajectory that failed its checks is kept for inspection, under a name that
            # no reader takes for a result.
            name = "trajectory.csv" if result.ok else "rejected_trajectory.csv"
            write_csv(result, tmp / name)
            if figures:
                save(states_figure(result), tmp / "states.png")
        if figures and (result.front is not None or result.blocked is not None):
            save(map_figure(result, detail), tmp / "map.png")  # and where a search was blocked
        if result.back is not None and result.scenario.traffic and figures:
            save(traffic_figure(result), tmp / "traffic.png")
        if result.back is not None and animate:
            write_animation(result, tmp / "animation.gif", progress_bar(
                f"{result.scenario.name}/{result.objective}: animation.gif") if progress
                else None)
        if result.experiment is not None:
            write_experiment_csv(result.experiment.closed, tmp / "experiment.csv")
            write_experiment_csv(result.experiment.open, tmp / "open_loop.csv")
            if result.experiment.replans is not None:
                write_replans_csv(result.experiment.replans, tmp / "replans.csv")
            if figures:
                save(tracking_figure(result), tmp / "tracking.png")
            if result.experiment.trials is not None:
                write_trials_csv(result.experiment.trials, tmp / "trials.csv")
                if figures:
                    save(trials_figure(result), tmp / "trials.png")
        text = json.dumps(summary_data or summary(result), indent=2, allow_nan=False)
        (tmp / "summary.json").write_text(text + "\n", encoding="utf-8")
        if finish is not None:
            finish(tmp)
        old = None
        if final.exists():
            old = parent / f".{result.objective}.old-{uuid.uuid4().hex[:8]}"
            os.replace(final, old)
        os.replace(tmp, final)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final

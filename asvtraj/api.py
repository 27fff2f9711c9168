"""The Python API: what ``asvtraj plan`` does, as three calls (docs/formats.md has the files).

    import asvtraj
    scenario = asvtraj.load("scenarios/paper.yaml")            # or a mapping of YAML keys
    result = asvtraj.plan(scenario, objective="min_control")   # nothing is written
    result.status, result.trajectory.t, result.trajectory.x    # numpy arrays, the CSV's columns
    result.summary                                             # what summary.json holds
    asvtraj.write_run(result, "results/")                      # the files asvtraj plan writes
    both = asvtraj.plan(scenario, objective="both")            # {"min_control": .., ...}

Bad input raises :class:`~asvtraj.errors.ScenarioError` (its message names the file, the
key and the line); a plan that finds no feasible trajectory comes back with its status word
(``result.ok`` is False, ``result.reason`` says why), never as an exception. The command line
is a shell over these same calls, so a script, a notebook or a ROS 2 node gets exactly the
trajectory and files the CLI would.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.backend.layout import ConstraintFamily
from asvtraj.errors import Status
from asvtraj.output.exports.registry import export_run, parse_formats, require_origin
from asvtraj.output.maps import DETAILS
from asvtraj.output.run_files import CSV_HEADER, csv_rows
from asvtraj.output.run_files import write_run as _write_folder
from asvtraj.output.summary import summary as _summary
from asvtraj.pipeline import PlanResult, with_budget
from asvtraj.pipeline import plan as _plan
from asvtraj.replanning.closed_loop import ReplanSettings
from asvtraj.replanning.replan import replan as _replan
from asvtraj.replanning.sailed import experiment_replanning, trials_replanning
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import OBJECTIVES, Pose, Scenario, TrafficVessel
from asvtraj.traffic.rulebook import RULES
from asvtraj.traffic.rules import Rulebook
from asvtraj.world.collision import build_world

__all__ = ["OBJECTIVE_CHOICES", "ReplanSettings", "Result", "TrajectoryColumns", "load", "plan",
           "replan", "write_run"]

OBJECTIVE_CHOICES = (*OBJECTIVES, "both")
FloatArray = NDArray[np.float64]


def load(source: str | Path | Mapping[str, Any]) -> Scenario:
    """A scenario from a YAML file (``str`` or ``Path``) or from a mapping of the same keys
    built in code, validated as strictly as the CLI does (:class:`ScenarioError` if not)."""
    if isinstance(source, Mapping):
        return parse_scenario(dict(source))
    return load_scenario(source)


@dataclass(frozen=True)
class TrajectoryColumns:
    """A planned trajectory as numpy arrays named as ``trajectory.csv``'s columns: one row per
    collocation knot, in time order (junction knots in both segments, as in the CSV), SI
    units, the frames of docs/scenario.md; ``lat``, ``lon`` with an origin, else None."""

    segment: NDArray[np.int64]
    t: FloatArray
    x: FloatArray
    y: FloatArray
    psi: FloatArray
    u: FloatArray
    v: FloatArray
    r: FloatArray
    u_dot: FloatArray
    v_dot: FloatArray
    r_dot: FloatArray
    tau_u: FloatArray
    tau_r: FloatArray
    F1: FloatArray  # noqa: N815 - the CSV's names
    F2: FloatArray  # noqa: N815
    lat: FloatArray | None = None
    lon: FloatArray | None = None
    _plan: PlanResult | None = field(default=None, repr=False, compare=False)

    @property
    def columns(self) -> tuple[str, ...]:
        """The column names, in the CSV's order."""
        return CSV_HEADER + (("lat", "lon") if self.lat is not None else ())

    def as_array(self) -> FloatArray:
        """(n, len(columns)) every column side by side, as the CSV holds them."""
        return np.column_stack([getattr(self, c) for c in self.columns]).astype(float)

    def sample(self, times: ArrayLike) -> TrajectoryColumns:
        """The trajectory at ``times`` (s, within [t[0], t[-1]]), by the trapezoidal scheme's
        own interpolation (quadratic states, linear thrusts and accelerations): what a
        controller running at a fixed rate reads (``--dt`` writes the same rows)."""
        from asvtraj.output.exports.runs import sampled_rows

        if self._plan is None or self._plan.trajectory is None:
            raise ValueError("sample() needs the columns of a plan (asvtraj.plan's result)")
        trajectory = self._plan.trajectory
        rows = np.array(sampled_rows(trajectory, np.atleast_1d(np.asarray(times, float))))
        return _columns(rows, self._plan)


def _columns(rows: NDArray[np.float64], run: PlanResult) -> TrajectoryColumns:
    frame = run.scenario.origin
    lat = lon = None
    if frame is not None and len(rows):
        lat, lon = (np.asarray(a, float) for a in frame.to_geodetic(rows[:, 2], rows[:, 3]))
    data: dict[str, Any] = {name: rows[:, i] for i, name in enumerate(CSV_HEADER)}  # by field
    data["segment"] = rows[:, 0].astype(np.int64)
    return TrajectoryColumns(**data, lat=lat, lon=lon, _plan=run)


@dataclass(frozen=True)
class Result:
    """One objective's plan: its status word, the trajectory (None unless ``ok``) and the
    ``summary.json`` mapping, everything the files of a run hold."""

    objective: str
    status: Status
    reason: str | None  # why it failed, and what to change (None when ok)
    trajectory: TrajectoryColumns | None
    summary: dict[str, Any]
    run: PlanResult = field(repr=False, compare=False)  # the pipeline's whole record

    @property
    def ok(self) -> bool:
        return self.status.ok


def _result(run: PlanResult) -> Result:
    trajectory = None
    if run.ok and run.trajectory is not None:
        trajectory = _columns(csv_rows(run.trajectory), run)
    return Result(run.objective, run.status, run.reason, trajectory, _summary(run), run)


@overload
def plan(scenario: Scenario | str | Path, objective: None = None, *,
         seed: int | None = ..., mode: str | None = ..., iterations: int | None = ...,
         time_budget_s: float | None = ..., simulate: bool = ..., trials: int = ...,
         workers: int | None = ..., executor: Executor | None = ...,
         constraints: Sequence[ConstraintFamily] = ..., rules: Rulebook | None = ...,
         replan: ReplanSettings | bool = ..., start_state: ArrayLike | None = ...,
         start_time: float | None = ...) -> Result: ...
@overload
def plan(scenario: Scenario | str | Path, objective: str | None, *,
         seed: int | None = ..., mode: str | None = ..., iterations: int | None = ...,
         time_budget_s: float | None = ..., simulate: bool = ..., trials: int = ...,
         workers: int | None = ..., executor: Executor | None = ...,
         constraints: Sequence[ConstraintFamily] = ..., rules: Rulebook | None = ...,
         replan: ReplanSettings | bool = ..., start_state: ArrayLike | None = ...,
         start_time: float | None = ...) -> Result | dict[str, Result]: ...


def plan(scenario: Scenario | str | Path, objective: str | None = None, *,
         seed: int | None = None, mode: str | None = None, iterations: int | None = None,
         time_budget_s: float | None = None, simulate: bool = False, trials: int = 0,
         workers: int | None = 1, executor: Executor | None = None,
         constraints: Sequence[ConstraintFamily] = (),
         rules: Rulebook | None = None, replan: ReplanSettings | bool = False,
         start_state: ArrayLike | None = None, start_time: float | None = None
         ) -> Result | dict[str, Result]:
    """Plan ``scenario`` (a :class:`Scenario`, or a path :func:`load` reads) for
    ``objective``: ``min_control``, ``min_acceleration``, ``both`` (a mapping by objective
    name), or None (the scenario's own). Writes nothing.

    The options are the CLI's: ``seed`` (the RRT*'s), ``mode`` (``joint`` or
    ``sequential``), ``iterations`` and ``time_budget_s`` (the RRT*'s budget), ``simulate``
    (sail each verified plan on the simulated boat) with ``trials`` Monte-Carlo trials,
    ``workers`` (processes for the objectives; None: as many as pay; more than one needs the
    usual ``if __name__ == "__main__":`` guard) or a caller's process pool as ``executor``.
    ``constraints`` adds constraint families of your own to every NLP the back-end solves
    (:class:`asvtraj.backend.layout.ConstraintFamily`; docs/architecture.md shows one), and
    ``rules`` a COLREGs rulebook of your own in place of
    :data:`asvtraj.traffic.rulebook.RULES` (one record a rule). ``replan`` (True, or
    :class:`~asvtraj.replanning.closed_loop.ReplanSettings`) sails the simulated plans (and the
    trials) closed loop re-planning as the vessels are observed (``simulate --replan``).
    ``start_state`` (x, y, psi, u, v, r: the velocity through the water) and ``start_time``
    (s after the departure) plan from a moving start instead of the scenario's.
    """
    if objective is not None and objective not in OBJECTIVE_CHOICES:
        raise ValueError(f"objective {objective!r} is not one of {', '.join(OBJECTIVE_CHOICES)}")
    if mode is not None and mode not in ("joint", "sequential"):
        raise ValueError(f"mode {mode!r} is not one of joint, sequential")
    if not isinstance(scenario, Scenario):
        scenario = load(scenario)
    scenario = with_budget(scenario, iterations, time_budget_s)
    if start_state is not None or start_time is not None:
        scenario = moved(scenario, start_state, start_time)
    objectives = OBJECTIVES if objective == "both" else (objective,) if objective else None
    settings = ReplanSettings() if replan is True else (replan or None)
    runs = _plan(scenario, objectives, seed=seed, mode=mode, simulate=simulate,
                 workers=workers, trials=0 if settings is not None else trials,
                 executor=executor, constraints=tuple(constraints),
                 rules=RULES if rules is None else rules)
    if settings is not None and simulate:
        runs = [_replanned(r, settings, trials, seed, executor) for r in runs]
    results = {r.objective: _result(r) for r in runs}
    return results if objective == "both" else results[runs[0].objective]


def moved(scenario: Scenario, state: ArrayLike | None, t: float | None) -> Scenario:
    """``scenario`` started from ``state`` (x, y, psi, u, v, r) at ``t`` s after the
    departure (either None: the scenario's own)."""
    if state is not None:
        x = np.asarray(state, dtype=float).reshape(6)
        scenario = replace(scenario, start=Pose(float(x[0]), float(x[1]), float(x[2])),
                           start_velocity=(float(x[3]), float(x[4]), float(x[5])))
    return scenario if t is None else replace(scenario, start_time=float(t))


def _replanned(run: PlanResult, settings: ReplanSettings, trials: int, seed: int | None,
               executor: Executor | None) -> PlanResult:
    """``run``'s experiment (and ``trials`` trials) sailed with re-planning."""
    if run.experiment is None:
        return run
    world = build_world(run.scenario)
    out = experiment_replanning(run, world, settings, run.seed if seed is None else seed)
    if trials > 0 and out.experiment is not None:
        count = trials_replanning(out, world, trials, run.seed if seed is None else seed,
                                  settings, executor)
        out = replace(out, experiment=replace(out.experiment, trials=count))
        if out.status.ok and count.collided:
            out = replace(out, status=Status.UNSAFE_IN_SIMULATION,
                          reason=f"{count.collided} of {len(count.runs)} Monte-Carlo trials "
                          "with re-planning collide")
    return out


def replan(result: Result, t: float, state: ArrayLike,
           traffic: Sequence[TrafficVessel] | None = None) -> Result:
    """A new plan from ``state`` (x, y, psi, u, v, r: the boat's, its velocity through the
    water) at ``t`` seconds of ``result``'s clock, for the other vessels as now observed
    (``traffic``: the scenario's records, e.g. AIS read up to that moment; None: as
    ``result`` predicted them), warm-started from the rest of ``result``, keeping the side
    each vessel is passed on unless that side no longer keeps its domain
    (:mod:`asvtraj.replanning.replan`). The result is like :func:`plan`'s; its summary's
    ``replan`` says how the re-plan went (its basis, time, sides, switches)."""
    run, info = _replan(result.run, t, state, None if traffic is None else tuple(traffic))
    out = _result(run)
    out.summary["replan"] = info.as_dict()
    return out


def write_run(result: Result | Mapping[str, Result], out_dir: str | Path, *,
              figures: bool = True, exports: str | Sequence[str] = (), dt: float | None = None,
              hold_s: float = 0.0, figure_detail: str = "auto", animate: bool = False,
              progress: bool = False, executor: Executor | None = None,
              mission_tolerance: float | None = None) -> Path | dict[str, Path]:
    """Write the files ``asvtraj plan --out out_dir`` writes for ``result`` (or each result of
    a mapping), ``out_dir/<scenario>/<objective>/``, each folder atomically; return the
    folders. ``figures=False`` skips the PNGs; ``exports`` (``"gpx,ros2"``, ``"all"`` or a
    sequence of names), ``dt`` (a resampled CSV), ``hold_s`` and ``figure_detail`` (``auto``,
    ``full``, ``plan`` or ``clean``) are ``--export``, ``--dt``, ``--hold`` and
    ``--figure-detail``; ``animate`` writes ``animation.gif`` too (``--animate``; a progress
    bar on stderr with ``progress``). With ``executor``, each objective is written on one of
    its processes. ``mission_tolerance`` (m) is ``--mission-tolerance``: how far the
    missions' legs may stray from the planned path (None: half what the plan keeps beyond
    the hull, :func:`asvtraj.output.exports.missions.mission_tolerance`)."""
    many = isinstance(result, Mapping)
    results = list(result.values()) if isinstance(result, Mapping) else [result]
    formats = parse_formats(exports) if isinstance(exports, str) else \
        parse_formats(",".join(exports)) if exports else ()
    for r in results:
        require_origin(formats, r.run.scenario.origin is not None, r.run.scenario.source)
    finish = functools.partial(export_run, formats=formats, dt=dt, hold_s=hold_s,
                               mission_tolerance=mission_tolerance)
    if figure_detail not in DETAILS:
        raise ValueError(f"figure_detail {figure_detail!r} is not one of {', '.join(DETAILS)}")
    jobs = [functools.partial(_write_folder, r.run, Path(out_dir), figures=figures,
                              finish=finish if r.ok and (formats or dt) else None,
                              summary_data=r.summary, detail=figure_detail, animate=animate,
                              progress=progress)
            for r in results]
    if executor is not None and len(jobs) > 1:
        folders = [f.result() for f in [executor.submit(job) for job in jobs]]
    else:
        folders = [job() for job in jobs]
    if many:
        return {r.objective: folder for r, folder in zip(results, folders, strict=True)}
    return folders[0]

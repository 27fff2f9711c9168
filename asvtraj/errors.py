"""The two ways a run can end badly, each with its own exit status.

* :class:`ScenarioError` -- the input is wrong (schema, numbers, geometry). The message names
  the file, the key path (``obstacles[2].radius``), the line where YAML knows it, and what to
  change. Exit status 2.
* :class:`PlanningFailed` -- the input is valid but no feasible trajectory was found (no path,
  solver infeasible, a time limit no boat can meet). It carries a status word that also goes
  into ``summary.json``. Exit status 1.

Neither carries a traceback to the user; the CLI prints ``str(error)`` only.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class Status(StrEnum):
    """How a stage or a run ended: one closed set of words (OMPL's ``PlannerStatus``), written
    as plain strings into ``summary.json`` and ``comparison.csv``."""

    OK = "ok"
    NO_PATH = "no_path"  # the RRT* found no path within its budget
    INVALID_START = "invalid_start"  # the planner cannot start there, and no berth leg leads out
    INVALID_GOAL = "invalid_goal"
    NO_CORRIDOR = "no_corridor"  # a leg no sailing corridor can hold
    TIME_LIMIT = "time_limit"  # a segment no boat can sail within segment_time_max
    INFEASIBLE = "infeasible"  # Ipopt found no trajectory meeting every bound
    VERIFICATION_FAILED = "verification_failed"  # a trajectory failed the independent checks
    # A verified plan whose simulated closed-loop run touched an obstacle or left the area.
    UNSAFE_IN_SIMULATION = "unsafe_in_simulation"
    # No plan keeps the safety distance from the other vessels (the reason names which, when).
    TRAFFIC_CONFLICT = "traffic_conflict"
    BAD_INPUT = "bad_input"  # a batch row whose scenario file is invalid
    ERROR = "error"  # a batch row that crashed (a bug)

    @property
    def ok(self) -> bool:
        return self is Status.OK


EXIT_OK = 0
EXIT_PLANNING_FAILED = 1
EXIT_BAD_INPUT = 2


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario: where (key path, line) and what."""

    key: str
    message: str
    line: int | None = None

    def render(self, file: str) -> str:
        where = f"{file}:{self.line}" if self.line is not None else file
        key = f" {self.key}:" if self.key else ""
        return f"{where}:{key} {self.message}"


class UsageError(Exception):
    """A request that cannot be met as given, outside any scenario file (an export format that
    needs an origin, a run folder with nothing to export): exit status 2."""

    exit_code = EXIT_BAD_INPUT


class ScenarioError(Exception):
    """Bad input: one or more problems in one scenario file (exit status 2)."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, file: str, problems: Problem | list[Problem] | tuple[Problem, ...]):
        self.file = str(file)
        self.problems = (problems,) if isinstance(problems, Problem) else tuple(problems)
        if not self.problems:
            raise ValueError("ScenarioError needs at least one problem")
        super().__init__(self.__str__())

    @classmethod
    def one(cls, file: str, key: str, message: str, line: int | None = None) -> ScenarioError:
        return cls(file, Problem(key, message, line))

    @property
    def key(self) -> str:
        """Key path of the first problem (``""`` for the whole file)."""
        return self.problems[0].key

    def __str__(self) -> str:
        return "\n".join(p.render(self.file) for p in self.problems)

    def __reduce__(self) -> tuple[type[ScenarioError], tuple[str, tuple[Problem, ...]]]:
        return ScenarioError, (self.file, self.problems)  # to cross to and from workers


class PlanningFailed(Exception):
    """A valid scenario for which no feasible trajectory was found (exit status 1).

    ``status`` is a short word (``no_path``, ``infeasible``, ``time_limit``, ...) that is
    written to ``summary.json``; ``reason`` says what happened and what to change;
    ``blocked`` (a ``traffic_conflict``) the vessel that blocked the search and when (s), for
    the map.
    """

    exit_code = EXIT_PLANNING_FAILED

    def __init__(self, status: Status, reason: str, segment: int | None = None,
                 blocked: tuple[str, float] | None = None):
        self.status = Status(status)
        self.reason = reason
        self.segment = segment
        self.blocked = blocked
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = f"segment {self.segment}: " if self.segment is not None else ""
        return f"{self.status}: {where}{self.reason}"

    def __reduce__(self) -> tuple[type[PlanningFailed],
                                  tuple[Status, str, int | None, tuple[str, float] | None]]:
        return PlanningFailed, (self.status, self.reason, self.segment, self.blocked)  # workers

"""asvtraj: collision-free trajectory planning for twin-thruster autonomous surface vehicles.

Implements and extends Wen, Yan, Yang, Liu and Gu, "Collision-free Trajectory Planning for
Autonomous Surface Vehicle": an RRT* front-end, axis-aligned sailing corridors, and
trapezoidal direct collocation solved with Ipopt through CasADi.

The stable Python API is the names below (:mod:`asvtraj.api`)::

    import asvtraj
    scenario = asvtraj.load("scenarios/paper.yaml")
    result = asvtraj.plan(scenario, objective="min_control")
    asvtraj.write_run(result, "results/")

The subpackages are the pipeline's stages, in the order the data flows (``docs/
architecture.md``): ``scenario`` -> ``world`` -> ``frontend`` -> ``backend`` -> ``check`` ->
``simulate`` -> ``replanning`` -> ``output``, with ``pipeline``, ``api``, ``batch`` and
``cli`` on top. They are
internals: their names may change between versions; the API's will not.
"""

from typing import TYPE_CHECKING

import lazy_loader

__version__ = "0.1.0"

# Loaded on first use, so `import asvtraj` (and the command line's start) stays light.
__getattr__, __dir__, _ = lazy_loader.attach(__name__, submod_attrs={
    "api": ["load", "plan", "replan", "write_run", "Result", "TrajectoryColumns",
            "ReplanSettings"],
    "errors": ["ScenarioError", "Status"],
    "scenario.records": ["Scenario"],
})
__all__ = ["ReplanSettings", "Result", "Scenario", "ScenarioError", "Status",
           "TrajectoryColumns", "__version__", "load", "plan", "replan", "write_run"]

if TYPE_CHECKING:  # for type checkers and editors: the same names, eagerly
    from asvtraj.api import (
        ReplanSettings,
        Result,
        TrajectoryColumns,
        load,
        plan,
        replan,
        write_run,
    )
    from asvtraj.errors import ScenarioError, Status
    from asvtraj.scenario.records import Scenario

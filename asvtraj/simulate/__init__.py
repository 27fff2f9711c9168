"""The experiment: the plan sailed on a boat that is not the planner's, by a tracking MPC,
closed loop and open loop, and in Monte-Carlo trials of what the planner did not know.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "boat": ["SimBoat"],
    "tracker": ["Tracker", "MpcSettings"],
    "experiment": ["Experiment", "Run", "run_experiment", "sail", "unsafe"],
    "trials": ["Trials", "Trial", "draw_trials", "run_trials"],
})

"""Re-planning on the water: a new plan from the boat's state for the vessels as observed
(:mod:`~asvtraj.replanning.replan`), and the closed loop that sails, observes and re-plans
(:mod:`~asvtraj.replanning.closed_loop`).

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "replan": ["replan", "ReplanInfo", "committed_sides"],
})

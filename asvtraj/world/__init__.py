"""The collision world: every obstacle's footprint in FCL (the only FCL import), the disc
the planner moves in it, and the margin kept beyond the hull.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "collision": ["World", "build_world"],
    "space": ["DiscSpace", "safety_radius", "edge_radius", "check_endpoints"],
    "margins": ["Margins", "Kept", "plan_margins", "grow", "DEFAULT_MARGIN"],
})

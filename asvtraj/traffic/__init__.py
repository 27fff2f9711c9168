"""Other vessels as the planner meets them: hull-to-hull clearance at the same instant, the
encounter each is by the COLREGs, the water each rule keeps own ship out of, and the verdict.

(Where each vessel is at any time is part of what is asked: :mod:`asvtraj.scenario.tracks`.)
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "clearance": ["hull_to_hull", "point_to_footprint", "in_vessel_frame"],
    "encounters": ["Encounter", "classify", "KINDS"],
    "rules": ["Zone", "zones", "Verdict", "judge"],
})

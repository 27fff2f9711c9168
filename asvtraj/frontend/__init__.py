"""The front-end: a route and its sailing corridors (the paper's Sec. III-B, IV-B): berth
legs, RRT*, the taut route, its timing among traffic, corridor chains, and one record per
segment for the back-end.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "stages": ["FrontEnd", "front_end"],
    "segments": ["SegmentPlan", "HeadingHold", "given_segments"],
    "rrtstar": ["plan_path", "RrtResult", "FreeSpace"],
    "route": ["extract_route", "Route"],
    "corridors": ["corridor_chain", "Polyline"],
    "berth": ["Berth", "find_berth"],
    "reference": ["shortest_path"],
    "timing": ["TrafficPlan", "plan_traffic"],
    "spacetime": ["Schedule", "plan_timed"],
})

"""Mission files from a finished run folder, one module a format family (MAVLink missions,
GIS tracks, robotics middleware) and one registry of formats and files.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "registry": ["FILES", "GEOGRAPHIC", "export_run", "parse_formats", "require_origin"],
    "runs": ["ExportError", "RunFiles", "read_trajectory", "resampled_rows"],
    "missions": ["mission_waypoints", "mission_tolerance"],
    "mavlink": ["ardupilot", "qgc"],
    "gis": ["gpx", "geojson"],
    "robotics": ["ros2", "moos"],
})

"""What a run leaves behind: its folder (trajectory.csv, summary.json, written atomically),
the figures, and the exports for autopilots, ground stations and ROS.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "run_files": ["write_run", "CSV_HEADER"],
    "summary": ["summary"],
    "maps": ["map_figure", "MapView", "MAP_LAYERS"],
    "trials_plots": ["trials_figure"],
    "plots": ["states_figure", "tracking_figure", "bar_chart"],
    "style": ["save"],
    "exports": ["export_run", "parse_formats", "require_origin", "ExportError", "FILES"],
})

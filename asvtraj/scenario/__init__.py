"""The first stage: what is asked. The frozen :class:`Scenario` and its settings, vessels,
the geographic frame, the other vessels' predicted tracks (and where they run over obstacles
or aground: ``grounding``), and the readers of scenario files (safe YAML, schema, GeoJSON,
AIS).

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "records": ["Scenario", "Pose", "Limits", "PlannerSettings", "OptimizerSettings",
        "Environment", "SimulationSettings", "TrafficVessel", "ColregsSettings", "OBJECTIVES"],
    "tracks": ["positions", "velocities", "footprints"],
    "vessel": ["Vessel", "PRESETS", "KINGFISHER", "HERON", "OTTER", "vessel_from"],
    "geo": ["LocalFrame"],
    "loader": ["load_scenario", "parse_scenario"],
})

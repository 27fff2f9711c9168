"""The back-end: trapezoidal direct collocation solved by Ipopt (the paper's Sec. IV): the
boat's equations, what one NLP asks, how it is transcribed and solved, and in which order.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "dynamics": ["Hydro", "MODELS", "dynamics_function", "state_derivative", "station_keeping"],
    "trajectory": ["Trajectory", "SegmentTrajectory"],
    "problem": ["RouteProblem"],
    "solve": ["IpoptSettings", "SolveFailed"],
    "strategies": ["BackEnd", "solve_objectives", "solve_route", "solve_joint",
        "solve_sequential", "objective_value"],
    "windows": ["goal_pose"],
    "integrate": ["forward_drift", "simulator"],
})

"""The simulated boat (:class:`SimBoat`): the planner's equations on richer numbers (added mass,
optional quadratic damping, thruster lag and saturation) in the scenario's current and wind;
see :mod:`asvtraj.simulate.experiment` for the sources.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.dynamics import Hydro, state_derivative
from asvtraj.scenario.records import Environment, SimulationSettings
from asvtraj.scenario.vessel import Vessel

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SimBoat:
    """The simulated boat and its environment."""

    name: str
    hydro: Hydro
    thruster_time_constant: float
    thrust_min: float
    thrust_max: float
    current: tuple[float, float] = (0.0, 0.0)
    wind: tuple[float, float] = (0.0, 0.0)
    # Gusts on top of the wind: (t, east, north) knots of a force (N), linear in between.
    gusts: tuple[tuple[float, float, float], ...] = ()

    def wind_at(self, t: float) -> tuple[float, float]:
        """The wind force (N, east and north) at time ``t``."""
        if not self.gusts:
            return self.wind
        g = np.asarray(self.gusts)
        return (self.wind[0] + float(np.interp(t, g[:, 0], g[:, 1])),
                self.wind[1] + float(np.interp(t, g[:, 0], g[:, 2])))

    @staticmethod
    def of(vessel: Vessel, settings: SimulationSettings, environment: Environment) -> SimBoat:
        base = Hydro.of(vessel)
        if settings.model == "planner":
            return SimBoat("planner", base, 0.0, vessel.thrust_min, vessel.thrust_max,
                           environment.current, environment.wind)
        xa, ya, na = settings.added_mass
        qu, qv, qr = vessel.quadratic_damping if settings.quadratic_damping is None \
            else settings.quadratic_damping
        hydro = Hydro(base.m11 + xa, base.m22 + ya, base.m33 + na, base.d11, base.d22,
                      base.d33, base.b, qu, qv, qr)
        return SimBoat("rich", hydro, settings.thruster_time_constant, vessel.thrust_min,
                       vessel.thrust_max, environment.current, environment.wind)

    def as_dict(self) -> dict[str, object]:
        h = self.hydro
        return {"name": self.name, "m11": h.m11, "m22": h.m22, "m33": h.m33,
                "damping": [h.d11, h.d22, h.d33],
                "quadratic_damping": [h.d11_quad, h.d22_quad, h.d33_quad],
                "thruster_time_constant": self.thruster_time_constant,
                "current": list(self.current), "wind": list(self.wind)}


def boat_derivative(boat: SimBoat, s: Array, command: Array, t: float) -> Array:
    """d/dt of [x y psi u_r v_r r F1 F2] (u_r, v_r: velocity relative to the water): the
    planner's equations (:func:`asvtraj.backend.dynamics.state_derivative`) on the boat's own
    numbers, in its current and wind, and first-order thruster lag."""
    wind = boat.wind_at(t)
    env = (boat.current[0], boat.current[1], wind[0], wind[1])
    xdot = state_derivative(boat.hydro, "fossen", s[:6], s[6:], env)
    lag = boat.thruster_time_constant
    df = (0.0, 0.0) if lag <= 0.0 else ((command[0] - s[6]) / lag, (command[1] - s[7]) / lag)
    return np.array([*xdot, *df])

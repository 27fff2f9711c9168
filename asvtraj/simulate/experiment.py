"""The "experiment": sail the plan on a boat that is not the planner's, and measure how well it
follows.

The paper sails its trajectories in Gazebo with the usv_gazebo_plugins Kingfisher and plots the
expected path (green) against the sailed one (blue). The question that answers is whether a
real boat, whose model differs from the planner's, can follow the plan. Here:

**The boat** (:class:`SimBoat`), deliberately richer than the planner's:

* added mass X_udot = Y_vdot = 5 kg, N_rdot = 1 kg m^2 on top of the rigid body, as the
  usv_gazebo_plugins Kingfisher configuration has it (bsb808/usv_gazebo_plugins,
  ``urdf/usv_gazebo_dynamics_plugin.xacro``: xDotU = yDotV = 5, nDotR = 1), with its Coriolis
  terms: for diagonal M_A, C_RB + C_A is Fossen's skew-symmetric form with
  m11 = m + X_udot, m22 = m + Y_vdot (Fossen 2011, Sec. 6.4);
* the vessel's quadratic damping (the real Kingfisher was measured at X_u|u| = 16.9
  N s^2/m^2 and N_r|r| = 139 N m s^2, bsb808/pub_usv_modeling), or another through
  ``simulation.quadratic_damping``;
* first-order thruster lag, T = 0.05 s (the Heron's Gazebo thrusters, heron/heron
  ``heron_description/urdf/snippets.xacro``), and thrust saturation at the vessel's limits;
* a current, modelled through the velocity relative to the water, nu_r = nu - nu_c:
  M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r = tau, eta_dot = R(psi) nu_r + V_c (Fossen 2011,
  Sec. 10.3, a constant irrotational current), and a wind as a constant force.

``simulation.model: planner`` gives the planner's own model instead (no added mass, no lag), to
check the controller and the integrator against the plan itself.

**The controller** (:class:`Tracker`) is a short-horizon nonlinear MPC built on the planner's
own equations: it uses only what a boat measures (position, heading, velocity over ground,
yaw rate), never the current, which it estimates from its own mispredictions.

**The runs**: closed loop, and open-loop replay of the planned thrusts, on the same boat.
Integration is fixed-step RK4 at ``simulation.dt`` (0.01 s), the controller running each step.
A closed-loop boat that fell behind the schedule sails on past the plan's end until it
arrives (at most :data:`LATE_SHARE` of the plan's duration longer).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

from asvtraj.backend.trajectory import Trajectory
from asvtraj.scenario.records import Scenario
from asvtraj.simulate.boat import SimBoat
from asvtraj.simulate.replans import ReplanRecord, replan_summary
from asvtraj.simulate.sailing import LATE_SHARE, Run, sail, unsafe
from asvtraj.simulate.tracker import DEFAULT_MPC, MpcSettings
from asvtraj.simulate.trials import Trials
from asvtraj.traffic.domains import ShipDomain
from asvtraj.world.collision import World

__all__ = ["LATE_SHARE", "Experiment", "Run", "run_experiment", "sail", "unsafe"]


@dataclass(frozen=True)
class Experiment:
    """The plan sailed on the simulated boat: closed loop, open loop, and (``--trials``) the
    Monte-Carlo trials."""

    boat: SimBoat
    closed: Run
    open: Run
    trials: Trials | None = None
    # With re-planning (simulate --replan): each re-plan of the closed loop, the plans it
    # followed in turn, and from when each was followed (asvtraj.replanning.closed_loop).
    replans: tuple[ReplanRecord, ...] | None = None
    plans: tuple[Trajectory, ...] = ()
    plans_from_s: tuple[float, ...] = ()

    def plan_at(self, t: float) -> Trajectory | None:
        """The plan the closed loop was following at ``t`` (None without re-planning)."""
        if not self.plans:
            return None
        return self.plans[max(bisect.bisect_right(self.plans_from_s, t) - 1, 0)]

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "boat": self.boat.as_dict(),
            "controller": "nonlinear MPC on the plan, with a current estimate"
            + ("; the plan re-made as the vessels are observed" if self.replans is not None
               else ""),
            "closed_loop": self.closed.metrics.as_dict(),
            "open_loop": self.open.metrics.as_dict()}
        if self.replans is not None:
            out["replans"] = replan_summary(self.replans)
        if self.trials is not None:
            out["trials"] = self.trials.as_dict()
        return out


def run_experiment(plan: Trajectory, scenario: Scenario, world: World,
                   settings_mpc: MpcSettings = DEFAULT_MPC,
                   domains: tuple[ShipDomain, ...] = ()) -> Experiment:
    """Closed-loop tracking and open-loop replay of ``plan`` on the scenario's boat."""
    boat = SimBoat.of(scenario.vessel, scenario.simulation, scenario.environment)
    return Experiment(boat, sail(plan, scenario, world, boat, True, settings_mpc,
                                 domains=domains),
                      sail(plan, scenario, world, boat, False, settings_mpc, domains=domains))



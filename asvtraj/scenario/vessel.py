"""Vessel parameters: a frozen record and named presets. Data only, no equations.

The equations that use these numbers live in :mod:`asvtraj.backend.dynamics` (Fossen 2011, ch. 6-7);
keeping the parameters apart lets the scenario loader apply overrides without importing CasADi
(the acados split between model parameters and the OCP).

Terms: *surge* u is forward speed, *sway* v is speed to port (left), *yaw rate* r is
anticlockwise. ``half_beam_b`` is the thruster lever arm b in tau_r = b (F1 - F2): F1 is the
starboard (right) thruster, so a larger F1 turns the boat anticlockwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any


@dataclass(frozen=True)
class Vessel:
    """Planner model of a twin-thruster, under-actuated surface vessel (SI units)."""

    name: str
    mass: float  # kg; M11 = M22 in the rigid-body inertia matrix
    inertia_z: float  # kg m^2; M33
    damping: tuple[float, float, float]  # (Xu, Yv, Nr): N s/m, N s/m, N m s/rad, linear
    half_beam_b: float  # m; thruster lever arm b
    length: float  # m; hull footprint length (bow to stern)
    width: float  # m; hull footprint width (beam)
    thrust_min: float  # N per thruster (negative: reverse)
    thrust_max: float  # N per thruster
    # (X_u|u|, Y_v|v|, N_r|r|): N s^2/m^2, N s^2/m^2, N m s^2/rad^2; D(nu) nu = D_l nu +
    # D_q |nu| nu (Fossen 2011, Sec. 6.4)
    quadratic_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    draught: float = 0.0  # m below the waterline: the least depth it needs (charts_from)

    @property
    def circumscribed_radius(self) -> float:
        """Radius of the smallest disc that holds the hull footprint at every heading (m)."""
        return math.hypot(self.length / 2.0, self.width / 2.0)

    def surge_drag(self, u: float) -> float:
        """The surge damping force at surge speed ``u`` (N): Xu u + X_u|u| |u| u."""
        return self.damping[0] * u + self.quadratic_damping[0] * abs(u) * u

    def steady_surge(self, thrust: float) -> float:
        """The surge speed (m/s) at which ``thrust`` (N, both thrusters, >= 0) balances the
        drag: the positive root of Xu u + X_u|u| u^2 = thrust."""
        return _root(self.quadratic_damping[0], self.damping[0], thrust)

    @property
    def steady_surge_max(self) -> float:
        """Top speed the thrusters can hold, full thrust against the drag (m/s)."""
        return self.steady_surge(2.0 * self.thrust_max)

    @property
    def steady_yaw_rate_max(self) -> float:
        """Largest steady yaw rate (rad/s): b (F_max - F_min) = Nr r + N_r|r| r^2."""
        return _root(self.quadratic_damping[2], self.damping[2],
                     self.half_beam_b * (self.thrust_max - self.thrust_min))

    def as_dict(self) -> dict[str, object]:
        """The contract's ``summary.json`` ``vessel`` block (plus the preset name)."""
        return {
            "name": self.name,
            "mass": self.mass,
            "inertia_z": self.inertia_z,
            "damping": list(self.damping),
            "half_beam_b": self.half_beam_b,
            "length": self.length,
            "width": self.width,
            "thrust_min": self.thrust_min,
            "thrust_max": self.thrust_max,
            "quadratic_damping": list(self.quadratic_damping),
            "draught": self.draught,
        }


def _root(quadratic: float, linear: float, force: float) -> float:
    """The positive u with quadratic u^2 + linear u = force (force >= 0)."""
    if quadratic <= 0.0:
        return force / linear
    return (-linear + math.sqrt(linear * linear + 4.0 * quadratic * force)) / (2.0 * quadratic)


# Clearpath Kingfisher M200 (the paper's boat).
# * mass 29 kg, inertia_z 2.8 kg m^2, damping Xu = Yv = Nr = 20: the paper, Sec. V-A
#   (M = diag(29, 29, 2.8), D = diag(20, 20, 20)). 29 kg also in heron/heron
#   kingfisher_description/urdf/base.urdf.xacro; D matches bsb808/usv_gazebo_plugins
#   urdf/usv_gazebo_dynamics_plugin.xacro (xU = yV = nR = 20).
# * hull 1.35 m x 0.98 m: collision box of bsb808/kingfisher_gazebo urdf/kingfisher_urdf.xacro.
# * b = 0.381 m: BOAT_WIDTH, the moment arm of Clearpath's own thrust allocation
#   (heron/heron_controller include/heron_controller/heron_constants.h, force_compensator.cpp:
#   tau_z = (R - L) * 0.381). Chosen over the paper's "half of the width" (0.49 m) because it is
#   where the thrusters are: the Heron URDF puts them at y = +-0.3777 m, an independent
#   manufacturer source within 1 %. (bsb808's report gives 0.88 m between thrusters, b = 0.44 m;
#   it disagrees with both manufacturer files, so we do not use it.)
# * thrust +20 N forward / -12 N reverse per thruster: bollard measurements on a real
#   Kingfisher (bsb808/pub_usv_modeling usv_modeling.tex). Measured beats the controller's
#   clamps (35 / 20 N, written for the newer Heron thrusters). The report's thrust-curve table
#   reads -6.1 N at full reverse; we take the text's -12 N and say so here.
# * quadratic damping X_u|u| = 16.9 N s^2/m^2, N_r|r| = 139.0 N m s^2/rad^2: measured on a
#   real Kingfisher (bsb808/pub_usv_modeling usv_modeling.tex, towing and turning trials).
#   Added to the paper's linear damping, as the real boat was measured (1 m/s then takes
#   36.9 of the 40 N forward; the report itself fits surge drag as 16.9 u^2 alone, "1.5 m/s
#   at 40 N", so the sum errs towards more drag, never less). Sway: no source measured it, so
#   Y_v|v| = 0 (the paper's linear 20 N s/m alone); sway speeds in our plans stay below
#   0.15 m/s, where a quadratic term of the surge's size would add under 0.4 N.
# Implied envelope (derived): full thrust holds 1.06 m/s (16.9 u^2 + 20 u = 40) and turns at
# 0.23 rad/s at most (139 r^2 + 20 r = 0.381 * 32): the real boat reaches neither the paper's
# 1.7 m/s nor its 30 deg/s, and the planner's thrust bounds say so before the limits do.
# * draught 0.15 m: the Heron user manual's "draft 150 mm" (heron/heron-user-manual
#   heron_usermanual.tex), the successor on the same 1.35 m hull; the Kingfisher's collision
#   box is 0.2 m deep (bsb808/kingfisher_gazebo).
KINGFISHER = Vessel(
    name="kingfisher",
    mass=29.0,
    inertia_z=2.8,
    damping=(20.0, 20.0, 20.0),
    half_beam_b=0.381,
    length=1.35,
    width=0.98,
    thrust_min=-12.0,
    thrust_max=20.0,
    quadratic_damping=(16.9, 0.0, 139.0),
    draught=0.15,
)

# The Kingfisher as the paper models it (Sec. V-A): the same boat with its linear damping
# alone, D = diag(20, 20, 20). Its envelope: steady surge 2 * 20 / 20 = 2.0 m/s, steady yaw
# rate 0.381 * 32 / 20 = 0.61 rad/s (the paper's limit is 0.52 rad/s). The paper's scenarios
# (scenarios/paper*.yaml) name it, so Table I is reproduced on the paper's own model.
KINGFISHER_PAPER = replace(KINGFISHER, name="kingfisher_paper",
                           quadratic_damping=(0.0, 0.0, 0.0))

# Clearpath Heron M300 (the Kingfisher's successor: same hull size, stronger thrusters).
# * mass 28 kg: heron/heron heron_description/urdf/base.xacro (3ccbef6, 2022).
# * inertia_z 10 kg m^2: the same URDF's izz (it sets ixx = iyy = izz = 10, a round value;
#   a 28 kg plate of 1.35 x 1.0 m would have 6.6 kg m^2). Yaw is damping-dominated (time
#   constant Iz / Nr = 1.7 s), so the plans are not sensitive to it.
# * damping Xu 16.45, Yv 15.80, Nr 6 (linear) and X_u|u| 2.942, Y_v|v| 2.762, N_r|r| 5
#   (quadratic): the Heron's UUV-simulator "fossen" model, heron/heron
#   heron_description/urdf/gazebo.xacro.
# * b = 0.3777 m: thruster positions y = +-0.377654 m in heron_description/urdf/base.xacro.
# * hull 1.35 x 1.0 m: the bounding box in heron_description/urdf/gazebo.xacro (the user
#   manual gives 1.30 x 0.94 m deployed; we keep the larger).
# * thrust +35 N / -20 N per thruster: MAX_FWD_THRUST / MAX_BCK_THRUST of Clearpath's driver,
#   heron/heron_controller include/heron_controller/heron_constants.h (the Gazebo model allows
#   +-35 N; the real driver clamps reverse at 20 N).
# Implied envelope: full thrust holds 2.83 m/s (rated 1.7 m/s: `limits.surge` binds) and
# 1.53 rad/s (`limits.yaw_rate_deg` binds).
# * draught 0.15 m: "draft 150 mm", heron/heron-user-manual heron_usermanual.tex (spec table).
HERON = Vessel(
    name="heron",
    mass=28.0,
    inertia_z=10.0,
    damping=(16.45, 15.80, 6.0),
    half_beam_b=0.3777,
    length=1.35,
    width=1.0,
    thrust_min=-20.0,
    thrust_max=35.0,
    quadratic_damping=(2.942, 2.762, 5.0),
    draught=0.15,
)

# Maritime Robotics Otter, as modelled in Fossen's Python Vehicle Simulator:
# cybergalactic/PythonVehicleSimulator src/python_vehicle_simulator/vehicles/otter.py
# (21cae21), Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed.
# * mass 80 kg: hull 55 kg + payload 25 kg (m, mp).
# * inertia_z 16.30 kg m^2: the rigid-body yaw inertia about the origin, from the file's
#   radius of gyration R66 = 0.25 L for the hull, the CG (0.2, 0, -0.2) m corrected for the
#   payload at (0, 0, -0.35) m, moved to the origin (H_rg^T MRB_CG H_rg); rigid body only, as
#   for the Kingfisher: added mass (Xudot = 5.5, Yvdot = 82.5, Nrdot = 25.1, the file's "best
#   practice" ratios) belongs in `simulation.added_mass`. With it, M66 = 41.4 kg m^2, the value
#   the file's own heading autopilot uses.
# * damping Xu = 24.4 g / Umax = 77.55 N s/m (Umax = 6 kn: full thrust holds top speed);
#   Nr = M66 / T_yaw = 41.4 N m s (T_yaw = 1 s). The file gives no linear sway damping (Yv = 0;
#   sway is resisted by quadratic cross-flow drag); a linear model needs one, so we take the
#   same rule as for yaw: Yv = M22 / T_sway = 162.5 N s/m with T_sway = 1 s.
# * quadratic damping: X_u|u| = 0 (the file has none in surge); Y_v|v| = 200.7 N s^2/m^2 and
#   N_r|r| = 464 N m s^2/rad^2: the file's strip-theory cross-flow drag (lib/gnc.py
#   crossFlowDrag, 0.5 rho T Cd_2D |v + x r| (v + x r) over the length) taken on its diagonal,
#   rho = 1026 kg/m^3, draft T = 0.195 m (80 kg over two pontoons of block coefficient 0.4),
#   Cd_2D = 1.004 (Hoerner's curve at B / 2T = 0.64): 0.5 rho T Cd L = 200.7 in sway and
#   0.5 rho T Cd L^4 / 32 = 50 in yaw, plus the file's extra yaw term 10 D66 |r| r = 414.
# * b = 0.395 m: y_pont, the propellers' lever arms +-0.395 m.
# * hull 2.0 x 1.08 m: L, B.
# * thrust +119.7 N / -66.7 N per propeller: the bollard pulls 0.5 x 24.4 g and 0.5 x 13.6 g
#   (n_max, n_min). Propeller lag T_n = 1.0 s in the file (0.1 s in earlier versions): set
#   `simulation.thruster_time_constant` to match.
# Implied envelope: steady surge 2 * 119.7 / 77.55 = 3.09 m/s (6 kn), steady yaw rate
# 0.36 rad/s (464 r^2 + 41.4 r = 0.395 * 186.4).
# * draught 0.19 m: the file's own T = nabla / (2 Cb B_pont L) with m + mp = 80 kg, rho 1026,
#   Cb 0.4, B_pont 0.25 m, L 2.0 m (0.195 m).
OTTER = Vessel(
    name="otter",
    mass=80.0,
    inertia_z=16.30,
    damping=(77.55, 162.5, 41.4),
    half_beam_b=0.395,
    length=2.0,
    width=1.08,
    thrust_min=-66.7,
    thrust_max=119.7,
    quadratic_damping=(0.0, 200.7, 464.0),
    draught=0.19,
)

PRESETS: dict[str, Vessel] = {v.name: v for v in (KINGFISHER, KINGFISHER_PAPER, HERON, OTTER)}

OVERRIDABLE = tuple(f.name for f in fields(Vessel) if f.name != "name")


def vessel_from(preset: str, **overrides: Any) -> Vessel:  # Vessel's own fields
    """A preset with some fields replaced (``dataclasses.replace``); names checked upstream."""
    return replace(PRESETS[preset], **overrides)

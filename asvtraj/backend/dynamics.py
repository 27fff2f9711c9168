"""The 3-DOF surface-vessel equations, written once in CasADi and used by the optimiser, the
verification and the simulator alike (the paper's Eq. 1; Fossen 2011, ch. 6-7).

    eta_dot = R(psi) nu,        M nu_dot = tau - C(nu) nu - D nu,
    tau = [tau_u, 0, tau_r] = [F1 + F2, 0, b (F1 - F2)]

with eta = (x, y, psi) in the earth frame (x east, y north, psi anticlockwise from +x) and
nu = (u, v, r) in the body frame (surge, sway to port, yaw rate anticlockwise).
M = diag(m11, m22, m33) and D(nu) nu = D_l nu + D_q |nu| nu, the linear and quadratic
damping (Fossen 2011, Sec. 6.4), |nu| smoothed for the optimiser (:data:`DRAG_SMOOTHING`).

Two Coriolis-centripetal matrices are offered (:data:`MODELS`):

* ``fossen`` (default): the rigid-body C_RB(nu) of Fossen (2011, Thm. 3.2), skew-symmetric,

      C = [[0, 0, -m22 v], [0, 0, m11 u], [m22 v, -m11 u, 0]],
      u_dot = (tau_u + m22 v r - d11 u) / m11
      v_dot = (-m11 u r - d22 v) / m22
      r_dot = (tau_r - (m22 - m11) u v - d33 r) / m33

  In a steady turn the only lateral force is sway drag, which must supply the centripetal
  force m u r, so the hull slips *outwards*: v = -m u r / d22 (v r < 0 for u > 0).
* ``paper``: the C(nu) printed in the paper, [[0, 0, m v], [0, 0, -m u], [m v, -m u, 0]], whose
  u r and v r terms have the opposite sign: u_dot = (tau_u - m v r - d11 u)/m,
  v_dot = (m u r - d22 v)/m. It is also energy-neutral (nu^T C nu = 0), so a passivity check
  does not catch it, but it makes the hull slide *into* a turn, which no boat does. Kept for
  reproducing the paper; every ``summary.json`` says which model ran.

Both agree on surge and yaw in straight running and on steady yaw rate (m11 = m22).
All functions build with ``vertcat`` so the same code runs on numbers and on symbols.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, TypeAlias, cast, overload

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.scenario.records import Environment
from asvtraj.scenario.vessel import Vessel

if TYPE_CHECKING:
    from typing_extensions import TypeIs

STATE_NAMES = ("x", "y", "psi", "u", "v", "r")
CONTROL_NAMES = ("F1", "F2")

# A number or a CasADi expression: every equation here runs on both.
Scalar: TypeAlias = float | ca.SX
# A state, thrust or environment vector: a CasADi column, numbers or a list of either.
Vector: TypeAlias = ca.SX | NDArray[np.float64] | Sequence[Scalar]


@dataclass(frozen=True)
class Hydro:
    """The numbers the equations need: diagonal inertia (with any added mass) and damping,
    optional quadratic damping, and the thruster lever arm."""

    m11: float
    m22: float
    m33: float
    d11: float
    d22: float
    d33: float
    b: float
    d11_quad: float = 0.0  # N s^2/m^2; quadratic surge drag, |u| u
    d22_quad: float = 0.0
    d33_quad: float = 0.0

    @staticmethod
    def of(vessel: Vessel) -> Hydro:
        """The planner's model of ``vessel``: rigid-body inertia, its linear and quadratic
        damping."""
        xu, yv, nr = vessel.damping
        return Hydro(vessel.mass, vessel.mass, vessel.inertia_z, xu, yv, nr, vessel.half_beam_b,
                     *vessel.quadratic_damping)


def thrust_to_tau(F1: Scalar, F2: Scalar,  # noqa: N803 - the paper's names
                  b: float) -> tuple[Scalar, Scalar]:
    """Thrust allocation (the paper's Eq. 3): (tau_u, tau_r) from the two thrusts."""
    return F1 + F2, b * (F1 - F2)


@overload
def tau_to_thrust(tau_u: float, tau_r: float, b: float) -> tuple[float, float]: ...
@overload
def tau_to_thrust(tau_u: Scalar, tau_r: Scalar, b: float) -> tuple[Scalar, Scalar]: ...
def tau_to_thrust(tau_u: Scalar, tau_r: Scalar, b: float) -> tuple[Scalar, Scalar]:
    """The inverse allocation: (F1, F2) from (tau_u, tau_r)."""
    return 0.5 * (tau_u + tau_r / b), 0.5 * (tau_u - tau_r / b)


def _coriolis_fossen(h: Hydro, u: Scalar, v: Scalar,
                     r: Scalar) -> tuple[Scalar, Scalar, Scalar]:
    """C(nu) nu for Fossen's skew-symmetric rigid-body matrix."""
    return -h.m22 * v * r, h.m11 * u * r, (h.m22 - h.m11) * u * v


def _coriolis_paper(h: Hydro, u: Scalar, v: Scalar,
                    r: Scalar) -> tuple[Scalar, Scalar, Scalar]:
    """C(nu) nu for the matrix printed in the paper (opposite sign on the u r, v r terms).

    Its last row, [m22 v, -m11 u, 0] nu, is Fossen's, and vanishes when m11 = m22."""
    return h.m22 * v * r, -h.m11 * u * r, (h.m22 - h.m11) * u * v


Coriolis: TypeAlias = Callable[[Hydro, Scalar, Scalar, Scalar], tuple[Scalar, Scalar, Scalar]]
MODELS: dict[str, Coriolis] = {"fossen": _coriolis_fossen, "paper": _coriolis_paper}


# m/s, rad/s: |x| in the quadratic damping D_q |x| x is taken as sqrt(x^2 + e^2), smooth for
# Ipopt (|x| x has a second derivative that jumps at 0) and the same in every model that uses
# these equations. It changes the force by less than D_q e^2 / 2 at any speed (at most
# 0.007 N m for the Otter's 464 N m s^2/rad^2 and 8.5e-4 N for the Kingfisher's surge):
# x (sqrt(x^2 + e^2) - |x|) <= e^2 / 2.
DRAG_SMOOTHING = 0.01


@overload
def _abs(x: float) -> float: ...
@overload
def _abs(x: Scalar) -> Scalar: ...
def _abs(x: Scalar) -> Scalar:
    """|x|, smoothed (see :data:`DRAG_SMOOTHING`)."""
    e2 = DRAG_SMOOTHING * DRAG_SMOOTHING
    return ca.sqrt(x * x + e2) if _symbolic(x) else math.sqrt(x * x + e2)


def _less_quadratic(force: Scalar, coefficient: float, x: Scalar) -> Scalar:
    """``force`` less the quadratic damping D_q |x| x (with D_q = 0, ``force`` itself: the
    linear models' expressions stay exactly what they were)."""
    return force - coefficient * _abs(x) * x if coefficient else force


def body_acceleration(h: Hydro, model: str, nu: Vector, tau_u: Scalar, tau_r: Scalar,
                      tau_v: Scalar = 0.0) -> tuple[Scalar, Scalar, Scalar]:
    """nu_dot = M^-1 (tau - C(nu) nu - D(nu) nu) as three expressions (u_dot, v_dot, r_dot).

    The thrusters give no sway force (the paper's tau_v = 0); ``tau_v`` is for outside forces
    such as wind. In a current, pass the velocity relative to the water (Fossen 2011,
    Sec. 10.3).
    """
    u, v, r = nu[0], nu[1], nu[2]
    cu, cv, cr = MODELS[model](h, u, v, r)
    du = _less_quadratic(tau_u - cu - h.d11 * u, h.d11_quad, u)
    dv = _less_quadratic(tau_v - cv - h.d22 * v, h.d22_quad, v)
    dr = _less_quadratic(tau_r - cr - h.d33 * r, h.d33_quad, r)
    return du / h.m11, dv / h.m22, dr / h.m33


def _symbolic(x: Scalar) -> TypeIs[ca.SX]:
    return isinstance(x, (ca.SX, ca.MX, ca.DM))


def kinematics(psi: Scalar, u: Scalar, v: Scalar,
               r: Scalar) -> tuple[Scalar, Scalar, Scalar]:
    """eta_dot = R(psi) nu (the paper's Eq. 1, first line)."""
    c, s = (ca.cos(psi), ca.sin(psi)) if _symbolic(psi) else (math.cos(psi), math.sin(psi))
    return c * u - s * v, s * u + c * v, r


def state_derivative(h: Hydro, model: str, x: Vector, F: Vector,  # noqa: N803
                     env: Vector | None = None) -> tuple[Scalar, ...]:
    """xdot = (eta_dot, nu_dot) for state x = [x y psi u v r] and thrusts F = [F1 F2].

    With ``env`` = (current east, current north, wind east, wind north) (m/s, m/s, N, N), u
    and v are the velocity relative to the water and (Fossen 2011, Sec. 10.3, an irrotational
    current)

        eta_dot = R(psi) nu_r + [V_c, 0],     M nu_r_dot = tau + R(psi)^T W - C nu_r - D nu_r,

    the wind W a force on the hull in the earth frame. Without it, the calm-water equations.
    Plain arithmetic: runs on floats (the verification's integrator) and on CasADi symbols
    (the optimiser) alike.
    """
    tau_u, tau_r = thrust_to_tau(F[0], F[1], h.b)
    psi, u, v, r = x[2], x[3], x[4], x[5]
    if env is None:
        return (*kinematics(psi, u, v, r), *body_acceleration(h, model, (u, v, r), tau_u, tau_r))
    wind_u, wind_v = earth_to_body(psi, env[2], env[3])
    nu_dot = body_acceleration(h, model, (u, v, r), tau_u + wind_u, tau_r, wind_v)
    dx, dy, dpsi = kinematics(psi, u, v, r)
    return (dx + env[0], dy + env[1], dpsi, *nu_dot)


@overload
def earth_to_body(psi: float, east: float, north: float) -> tuple[float, float]: ...
@overload
def earth_to_body(psi: Scalar, east: Scalar, north: Scalar) -> tuple[Scalar, Scalar]: ...
def earth_to_body(psi: Scalar, east: Scalar, north: Scalar) -> tuple[Scalar, Scalar]:
    """An earth-frame vector (east, north) in the body frame: R(psi)^T times it."""
    c, s = (ca.cos(psi), ca.sin(psi)) if _symbolic(psi) else (math.cos(psi), math.sin(psi))
    return c * east + s * north, -s * east + c * north


def station_keeping(h: Hydro, model: str, current: tuple[float, float],
                    wind: tuple[float, float]) -> tuple[float, tuple[float, float, float],
                                                        tuple[float, float]]:
    """How a twin-thruster boat holds station over ground: its heading psi*, its velocity
    through the water there and the thrusts (F1, F2) that hold it.

    At rest over ground the water flows past at nu_r = -R(psi)^T V_c; with no sway thrust,
    the sway equation balances only when the hull lies along the push of the current's drag
    and the wind, P = d22 V_c + W, and it faces into it (so the surge thrust is ahead, the
    stronger). Then r = 0, u_dot = r_dot = 0 fix tau_u and tau_r (the yaw moment is the Munk
    moment, zero when m11 = m22)."""
    speed = math.hypot(*current)
    psi = Environment(current, wind).holding_heading(h.d22 + h.d22_quad * speed)
    if h.d22_quad:
        psi = _sway_balanced(h, psi, current, wind)
    u, v = earth_to_body(psi, -current[0], -current[1])
    wind_u, wind_v = earth_to_body(psi, *wind)
    cu, _, cr = cast("tuple[float, float, float]", MODELS[model](h, u, v, 0.0))  # floats in
    drag = cu + h.d11 * u
    if h.d11_quad:
        drag += h.d11_quad * _abs(u) * u
    return psi, (u, v, 0.0), tau_to_thrust(drag - wind_u, cr, h.b)


def _sway_balanced(h: Hydro, psi: float, current: tuple[float, float],
                   wind: tuple[float, float]) -> float:
    """The heading near ``psi`` at which the sway forces balance exactly, the quadratic sway
    damping included (the closed form holds for linear damping; with a quadratic term and a
    wind the sway speed through the water is not the current's): Newton on
    d22 v + d22q |v| v = W_v, a few steps from the linear answer."""
    def residual(angle: float) -> float:
        _, v = earth_to_body(angle, -current[0], -current[1])
        _, wind_v = earth_to_body(angle, *wind)
        return h.d22 * v + h.d22_quad * _abs(v) * v - wind_v

    for _ in range(20):
        f = residual(psi)
        slope = (residual(psi + 1e-6) - residual(psi - 1e-6)) / 2e-6
        if abs(f) < 1e-12 or slope == 0.0:
            break
        psi -= max(-0.5, min(0.5, f / slope))
    return psi


@lru_cache(maxsize=64)
def dynamics_function(hydro: Hydro, model: str, environment: bool = False) -> ca.Function:
    """``f(x[6], F[2]) -> (xdot[6], nu_dot[3], tau[2])`` as a CasADi Function with named I/O;
    with ``environment``, a third input ``env[4]`` (see :func:`state_derivative`).

    Memoised: building it is pure, and every solver and check in a process shares one copy.
    """
    if model not in MODELS:
        raise ValueError(f"unknown model {model!r}; use one of {', '.join(MODELS)}")
    x = ca.SX.sym("x", 6)
    F = ca.SX.sym("F", 2)  # noqa: N806
    env = ca.SX.sym("env", 4) if environment else None
    xdot = ca.vertcat(*state_derivative(hydro, model, x, F, env))
    tau = ca.vertcat(*thrust_to_tau(F[0], F[1], hydro.b))
    inputs, names = ([x, F, env], ["x", "F", "env"]) if env is not None else ([x, F], ["x", "F"])
    return ca.Function("asv_dynamics", inputs, [xdot, xdot[3:6], tau], names,
                       ["xdot", "nu_dot", "tau"])

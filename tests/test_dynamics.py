"""The equations, pinned by hand: signs, steady states, allocation, one definition."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj.backend.dynamics import (
    DRAG_SMOOTHING,
    MODELS,
    Hydro,
    body_acceleration,
    dynamics_function,
    state_derivative,
    station_keeping,
    tau_to_thrust,
    thrust_to_tau,
)
from asvtraj.scenario.vessel import KINGFISHER, KINGFISHER_PAPER, OTTER

H = Hydro.of(KINGFISHER_PAPER)  # the paper's model: linear damping, the hand values below
REAL = Hydro.of(KINGFISHER)  # the real boat's: its measured quadratic drag too


@pytest.mark.parametrize("model, m22", [("fossen", 29.0), ("fossen", 34.0), ("paper", 29.0)])
def test_coriolis_does_no_work(model: str, m22: float) -> None:
    # Fossen's C is skew-symmetric for any diagonal M; the paper's is only energy-neutral for
    # m11 = m22 (it is symmetric), which is why a passivity test cannot tell them apart.
    rng = np.random.default_rng(0)
    for u, v, r in rng.normal(size=(50, 3)):
        cu, cv, cr = MODELS[model](Hydro(29, m22, 3.5, 1, 1, 1, 0.4), u, v, r)
        assert u * cu + v * cv + r * cr == pytest.approx(0.0, abs=1e-12)


def test_fossen_rows_by_hand() -> None:
    # m11 u_dot = tau_u + m22 v r - d11 u, with m = 29, d = 20.
    du, dv, dr = body_acceleration(H, "fossen", (1.0, 0.2, 0.1), 10.0, 1.0)
    assert du == pytest.approx((10.0 + 29 * 0.2 * 0.1 - 20 * 1.0) / 29)
    assert dv == pytest.approx((-29 * 1.0 * 0.1 - 20 * 0.2) / 29)
    assert dr == pytest.approx((1.0 - 20 * 0.1) / 2.8)


def test_sway_accelerations_in_a_turn_have_opposite_signs() -> None:
    nu = (1.0, 0.0, 0.2)  # moving ahead, turning to port
    fossen = body_acceleration(H, "fossen", nu, 20.0, 0.0)[1]
    paper = body_acceleration(H, "paper", nu, 20.0, 0.0)[1]
    assert fossen < 0.0 < paper  # Fossen slips outwards (to starboard), the paper inwards
    assert fossen == pytest.approx(-paper)


def test_steady_surge_is_thrust_over_damping() -> None:
    tau_u = 13.0
    du, dv, dr = body_acceleration(H, "fossen", (tau_u / 20.0, 0.0, 0.0), tau_u, 0.0)
    assert (du, dv, dr) == pytest.approx((0.0, 0.0, 0.0))


def test_steady_yaw_rate_is_torque_over_damping() -> None:
    dr = body_acceleration(H, "fossen", (0.0, 0.0, 3.0 / 20.0), 0.0, 3.0)[2]
    assert dr == pytest.approx(0.0)


def test_steady_turn_slips_outwards() -> None:
    # Euler to steady state under tau = [20 N, 2 N m]: DOMAIN.md's table (u 0.979, v -0.142).
    nu = np.zeros(3)
    for _ in range(60_000):
        nu = nu + 1e-3 * np.array(body_acceleration(H, "fossen", nu, 20.0, 2.0))
    u, v, r = nu
    assert r == pytest.approx(0.1, abs=1e-3)
    assert v < 0 and v * r < 0
    assert v == pytest.approx(-29 * u * r / 20, rel=0.02)


def test_allocation_round_trip() -> None:
    tau_u, tau_r = thrust_to_tau(12.0, 5.0, 0.381)
    assert (tau_u, tau_r) == pytest.approx((17.0, 0.381 * 7.0))
    assert tau_to_thrust(tau_u, tau_r, 0.381) == pytest.approx((12.0, 5.0))


@pytest.mark.parametrize("model", list(MODELS))
def test_casadi_function_and_floats_agree(model: str) -> None:
    f = dynamics_function(H, model)
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, F = rng.normal(size=6), rng.normal(size=2) * 10  # noqa: N806
        xdot = np.asarray(f(x, F)[0]).ravel()
        assert xdot == pytest.approx(state_derivative(H, model, x.tolist(), F.tolist()))
        c, s = math.cos(x[2]), math.sin(x[2])
        assert xdot[:2] == pytest.approx([c * x[3] - s * x[4], s * x[3] + c * x[4]])


def test_the_planners_model_has_the_quadratic_drag_by_hand() -> None:
    """Fossen (2011, Sec. 6.4): D(nu) nu = D_l nu + D_q |nu| nu; the Kingfisher's measured
    X_u|u| = 16.9, N_r|r| = 139 (|x| smoothed by sqrt(x^2 + e^2), e = 0.01)."""
    assert (REAL.d11_quad, REAL.d22_quad, REAL.d33_quad) == (16.9, 0.0, 139.0)
    du, dv, dr = body_acceleration(REAL, "fossen", (1.0, 0.2, 0.1), 40.0, 3.0)
    smooth = math.hypot(1.0, DRAG_SMOOTHING)
    assert du == pytest.approx((40.0 + 29 * 0.2 * 0.1 - 20 * 1.0 - 16.9 * smooth) / 29)
    assert dv == pytest.approx((-29 * 1.0 * 0.1 - 20 * 0.2) / 29)  # no sway term measured
    assert dr == pytest.approx((3.0 - 20 * 0.1 - 139 * math.hypot(0.1, DRAG_SMOOTHING) * 0.1)
                               / 2.8)


def test_the_smoothing_changes_the_drag_by_less_than_its_bound() -> None:
    """x (sqrt(x^2 + e^2) - |x|) <= e^2 / 2 at every speed, so the force is within
    D_q e^2 / 2 of the exact quadratic drag."""
    for x in np.linspace(-3.0, 3.0, 601):
        exact = 139.0 * abs(x) * x
        got = -(body_acceleration(Hydro(1, 1, 1, 0, 0, 0, 1, 0, 0, 139.0), "fossen",
                                  (0.0, 0.0, x), 0.0, 0.0)[2])
        assert abs(got - exact) <= 139.0 * DRAG_SMOOTHING ** 2 / 2 + 1e-12


def test_real_drag_steady_surge_and_turn() -> None:
    """Full thrust holds 1.06 m/s (16.9 u^2 + 20 u = 40 N) and turns at 0.23 rad/s at most:
    the issue's numbers (1 m/s takes 36.9 N; 0.3 rad/s 18.5 N m)."""
    u = KINGFISHER.steady_surge_max
    assert u == pytest.approx(1.057, abs=1e-3)
    assert body_acceleration(REAL, "fossen", (u, 0.0, 0.0), 40.0, 0.0)[0] == \
        pytest.approx(0.0, abs=1e-4)
    assert KINGFISHER.surge_drag(1.0) == pytest.approx(36.9)
    assert pytest.approx(18.51) == 20 * 0.3 + 139 * 0.3 ** 2
    assert math.degrees(KINGFISHER.steady_yaw_rate_max) == pytest.approx(13.3, abs=0.1)


def test_holding_station_balances_every_axis_with_quadratic_sway_drag() -> None:
    """With the Otter's 200.7 N s^2/m^2 of sway drag and a wind across the current the
    closed form of the heading is not exact; the heading found holds station exactly."""
    h = Hydro.of(OTTER)
    psi, nu, thrust = station_keeping(h, "fossen", (0.1, -0.15), (1.0, 0.5))
    xdot = state_derivative(h, "fossen", [0.0, 0.0, psi, *nu], list(thrust),
                            (0.1, -0.15, 1.0, 0.5))
    assert xdot == pytest.approx([0.0] * 6, abs=1e-9)

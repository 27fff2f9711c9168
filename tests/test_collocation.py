"""The back-end on hand-built points and on the paper's own waypoints and corridors."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest

from asvtraj.backend import strategies
from asvtraj.backend.calibration import PAPER_TOTALS, route_problem
from asvtraj.backend.dynamics import Hydro, state_derivative
from asvtraj.backend.integrate import forward_drift
from asvtraj.backend.problem import DEFAULT_TIME_WEIGHT, RouteProblem
from asvtraj.backend.solve import SolveFailed
from asvtraj.backend.strategies import (
    REFINE_DRIFT,
    objective_value,
    refine,
    solve_joint,
    solve_sequential,
    solve_step,
)
from asvtraj.backend.trajectory import SegmentTrajectory
from asvtraj.backend.transcription import transcribe
from asvtraj.backend.windows import nlp_for
from asvtraj.check.verify import verify
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.records import Limits, OptimizerSettings
from asvtraj.scenario.vessel import KINGFISHER, KINGFISHER_PAPER, Vessel
from asvtraj.world.collision import build_world

from .conftest import PAPER_FIXED


@pytest.fixture(scope="module")
def paper():
    s = load_scenario(PAPER_FIXED)
    runs = {}
    for objective in ("min_control", "min_acceleration"):
        spec = route_problem(s, objective)
        seq = solve_sequential(spec)
        runs[objective] = (spec, seq, solve_joint(spec, warm=seq.trajectory))
    return s, build_world(s), runs


def _open_water(length: float = 30.0, time_max: float = 60.0,
                vessel: Vessel = KINGFISHER_PAPER, **options: object) -> RouteProblem:
    area = Box(-5, length + 5, -10, 10)
    return RouteProblem.through([[0.0, 0.0], [length, 0.0]], (area,), area=area,
                                start_heading=0.0, goal_heading=0.0,
                                limits=Limits(segment_time_max=time_max), vessel=vessel,
                                **options)


def test_trapezoidal_defect_at_a_hand_built_point() -> None:
    spec = replace(_open_water(), intervals=4)
    nlp, _ = nlp_for(spec, 0, 1)
    rng = np.random.default_rng(3)
    X = rng.normal(size=(5, 6))  # noqa: N806
    F = rng.normal(size=(5, 2)) * 5  # noqa: N806
    T = np.array([2.0])  # noqa: N806
    g = np.asarray(nlp.functions(nlp.pack(X, F, T), 0.0)[1]).ravel()
    h = Hydro.of(KINGFISHER_PAPER)
    f = [np.array(state_derivative(h, "fossen", X[k].tolist(), F[k].tolist())) for k in range(5)]
    for k in range(4):
        by_hand = X[k + 1] - X[k] - 0.5 * (2.0 / 4) * (f[k] + f[k + 1])
        assert g[6 * k:6 * k + 6] * nlp.layout.x_scale == pytest.approx(by_hand, abs=1e-12)


def test_straight_run_settles_at_steady_surge() -> None:
    be = solve_sequential(_open_water())
    seg = be.trajectory.segments[0]
    steady = np.abs(seg.nu_dot[:, 0]) < 1e-3
    assert steady.sum() > 5
    # u = tau_u / Xu wherever the boat cruises (surge equation with v = r = 0).
    assert seg.x[steady, 3] == pytest.approx(seg.tau[steady, 0] / 20.0, rel=1e-3)
    assert np.abs(seg.x[:, 4]).max() < 1e-6 and np.abs(seg.x[:, 5]).max() < 1e-6


def test_with_the_real_drag_the_boat_cruises_where_its_thrust_holds_it() -> None:
    """The real Kingfisher (X_u|u| = 16.9): wherever it cruises, tau_u = Xu u + X_u|u| u^2;
    at the default cruise speed (0.74 m/s, where straight running takes 60 % of the forward
    thrust), with the thrusts kept within 80 % of their limits (the controller's reserve)."""
    cruise = OptimizerSettings().cruise(KINGFISHER)
    assert cruise == pytest.approx(0.739, abs=1e-3)
    spec = _open_water(vessel=KINGFISHER, formulation="asvtraj", cruise_speed=cruise,
                       thrust_reserve=0.2)
    seg = solve_joint(spec).trajectory.segments[0]
    steady = (np.abs(seg.nu_dot[:, 0]) < 1e-3) & (seg.x[:, 3] > 0.1)  # cruising, not at rest
    assert steady.sum() > 5
    u = seg.x[steady, 3]
    assert seg.tau[steady, 0] == pytest.approx(20.0 * u + 16.9 * u * u, rel=1e-3)
    assert u == pytest.approx(cruise, rel=0.05)
    assert seg.F.max() <= 0.8 * KINGFISHER.thrust_max + 1e-6
    assert seg.F.min() >= 0.8 * KINGFISHER.thrust_min - 1e-6


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_paper_waypoints_solve_with_continuous_junctions(paper, objective) -> None:
    s, world, runs = paper
    spec, seq, joint = runs[objective]
    for be in (seq, joint):
        assert all(sv.status == "ok" for sv in be.solves)
        segs = be.trajectory.segments
        assert len(segs) == 4
        for a, b in zip(segs[:-1], segs[1:], strict=True):
            assert a.t[-1] == pytest.approx(b.t[0])
            assert a.x[-1] == pytest.approx(b.x[0], abs=1e-9)  # state
            assert a.F[-1] == pytest.approx(b.F[0], abs=1e-9)  # thrust
            assert a.nu_dot[-1] == pytest.approx(b.nu_dot[0], abs=1e-9)  # acceleration
        # Waypoints are passed, the goal is reached at rest, heading east.
        for seg, wp in zip(segs[:-1], s.waypoints, strict=True):
            assert seg.x[-1, :2] == pytest.approx(wp, abs=1e-6)
        end = segs[-1]
        assert end.x[-1, :2] == pytest.approx(s.goal.xy, abs=1e-6)
        assert math.cos(end.x[-1, 2]) == pytest.approx(1.0, abs=1e-9)
        assert end.x[-1, 3:] == pytest.approx(0.0, abs=1e-9)
        assert end.F[-1] == pytest.approx(0.0, abs=1e-9)
        # Bounds and corridors at every knot.
        for seg, box in zip(segs, s.corridors, strict=True):
            assert box.contains(seg.x[:, :2], 1e-6)
            assert np.all(seg.x[:, 3] >= -0.1 - 1e-6) and np.all(seg.x[:, 3] <= 1.7 + 1e-6)
            assert np.all(np.abs(seg.x[:, 5]) <= math.pi / 6 + 1e-6)
            assert np.all(seg.F >= -12 - 1e-6) and np.all(seg.F <= 20 + 1e-6)
            assert seg.duration <= 35 + 1e-9
        assert be.cost == pytest.approx(objective_value(be.trajectory, spec), rel=1e-9)
        assert be.cost == pytest.approx(_objective_by_hand(be.trajectory, spec), rel=1e-9)


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_joint_is_no_worse_than_sequential(paper, objective) -> None:
    _, _, runs = paper
    _, seq, joint = runs[objective]
    assert joint.cost <= seq.cost + 1e-9


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_calibrated_weights_give_the_papers_totals(paper, objective) -> None:
    _, _, runs = paper
    _, seq, _ = runs[objective]
    assert seq.time_weight == DEFAULT_TIME_WEIGHT[objective]
    assert seq.trajectory.duration == pytest.approx(PAPER_TOTALS[objective], rel=0.02)


def test_forward_simulation_drift_is_small_and_second_order(paper) -> None:
    s, world, runs = paper
    spec, seq, _ = runs["min_control"]
    check = verify(seq.trajectory, world, s.vessel, s.limits, spec.segments, s.goal)
    assert max(check.drift_m) < 0.05
    coarse = solve_sequential(replace(spec, intervals=20))
    fine = solve_sequential(replace(spec, intervals=40))
    d_coarse = verify(coarse.trajectory, world, s.vessel, s.limits, spec.segments, s.goal).drift_m
    d_fine = verify(fine.trajectory, world, s.vessel, s.limits, spec.segments, s.goal).drift_m
    ratios = np.array(d_coarse) / np.array(d_fine)
    assert np.all((ratios > 2.5) & (ratios < 6.0)), ratios  # trapezoid: h^2, so about 4


def test_the_forward_simulation_agrees_with_an_independent_integrator() -> None:
    """CVODES on the thrust spline against scipy's RK45 on the same equations, each interval
    on its own, in a current and a wind: the knots agree to well below a millimetre, so the
    verification's drift is the trapezoid rule's, not the integrator's."""
    from scipy.integrate import solve_ivp

    rng = np.random.default_rng(3)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.3, 0.8, 12)])
    F = rng.uniform(-5.0, 20.0, (len(t), 2))  # noqa: N806
    env = (0.2, -0.1, 1.5, 0.5)
    hydro = Hydro.of(KINGFISHER)
    x = np.empty((len(t), 6))
    x[0] = [1.0, 2.0, 0.4, 0.3, 0.0, 0.1]
    for k in range(len(t) - 1):
        slope = (F[k + 1] - F[k]) / (t[k + 1] - t[k])

        def rhs(time: float, s: np.ndarray, k: int = k, slope: np.ndarray = slope) -> list:
            thrust = F[k] + slope * (time - t[k])
            return list(state_derivative(hydro, "fossen", s.tolist(), thrust.tolist(), env))

        x[k + 1] = solve_ivp(rhs, (t[k], t[k + 1]), x[k], rtol=1e-10, atol=1e-11).y[:, -1]
    seg = SegmentTrajectory(t=t, x=x, F=F, xdot=np.zeros_like(x), tau=np.zeros_like(F))
    drift, sim = forward_drift(seg, hydro, "fossen", env)
    assert np.abs(sim - x).max() < 1e-6 and drift < 1e-6
    shifted = replace(seg, F=F + [3.0, 0.0])  # a thrust the knots did not follow
    assert forward_drift(shifted, hydro, "fossen", env)[0] > 0.01


def test_each_shape_is_built_once(paper) -> None:
    s, _, _ = paper
    spec = route_problem(s, "min_control")
    solve_sequential(spec)
    hits = transcribe.cache_info().hits
    again = solve_sequential(spec)
    assert again.build_s == 0.0 and transcribe.cache_info().hits > hits


def test_impossible_time_limit_fails_fast_naming_the_segment() -> None:
    spec = _open_water(length=20.0, time_max=3.0)
    started = time.perf_counter()
    with pytest.raises(SolveFailed) as info:
        solve_sequential(spec)
    assert time.perf_counter() - started < 1.0
    assert info.value.status == "time_limit" and info.value.segment == 1
    assert "segment_time_max = 3 s" in info.value.reason


def test_infeasible_dynamics_report_the_worst_constraint_group() -> None:
    # 20 m from rest to rest in 11 s passes the speed-limit bound (10.2 s) but not the
    # dynamics (reaching 1.7 m/s alone takes 2.8 s at full thrust): Ipopt must give up.
    spec = _open_water(length=20.0, time_max=11.0)
    with pytest.raises(SolveFailed) as info:
        solve_sequential(spec)
    assert info.value.status == "infeasible" and info.value.segment == 1
    assert "most violated constraint group is" in info.value.reason


def test_acceleration_bounds_hold_at_every_knot() -> None:
    spec = _open_water(length=20.0, time_max=60.0)
    spec = replace(spec, limits=replace(spec.limits, surge_accel=(-0.05, 0.05),
                                        yaw_accel=(-0.2, 0.2)))
    free = solve_sequential(_open_water(length=20.0, time_max=60.0))
    bounded = solve_sequential(spec)
    seg = bounded.trajectory.segments[0]
    assert np.abs(free.trajectory.segments[0].nu_dot[:, 0]).max() > 0.05  # the bound bites
    assert np.all(np.abs(seg.nu_dot[:, 0]) <= 0.05 + 1e-6)
    assert np.all(np.abs(seg.nu_dot[:, 2]) <= 0.2 + 1e-6)
    assert bounded.trajectory.duration > free.trajectory.duration


def test_sequential_backtracks_when_a_segment_cannot_go_on() -> None:
    """A hairpin: sail 13 m east, then come back 3 m in a corridor only 0.2 m wide. Greedy,
    the first segment (minimum acceleration) arrives at 1 m/s and the second cannot stop in
    its corridor; sequential mode then solves the two together from the start, once."""
    spec = RouteProblem.through([[2.0, 10.0], [15.0, 10.0], [12.0, 10.0]],
                                (Box(1, 15.1, 9, 11), Box(11.9, 15.1, 9.9, 10.1)),
                                area=Box(0, 30, 0, 20), start_heading=0.0,
                                goal_heading=math.pi, limits=Limits(), vessel=KINGFISHER,
                                objective="min_acceleration")
    start = (np.array([2.0, 10.0, 0.0, 0.0, 0.0, 0.0]), np.zeros(2), 0.0)
    nlp, _ = nlp_for(spec, 0, 1)
    greedy = solve_step(spec, nlp, 0, start)
    assert greedy.end[0][3] > 0.5  # it arrives fast
    with pytest.raises(SolveFailed):
        solve_step(spec, nlp, 1, greedy.end)
    back = solve_sequential(spec)
    assert back.mode == "sequential" and len(back.trajectory.segments) == 2
    assert back.solves[0] == replace(back.solves[1], index=1)  # one solve for both
    first, second = back.trajectory.segments
    assert first.x[-1, :2] == pytest.approx([15.0, 10.0], abs=1e-6)
    assert np.all(second.x[:, 1] >= 9.9 - 1e-6) and np.all(second.x[:, 1] <= 10.1 + 1e-6)
    assert second.x[-1, 3:] == pytest.approx(np.zeros(3), abs=1e-6)


def _corner(objective: str, formulation: str = "asvtraj", free: bool = True) -> RouteProblem:
    """An L round a corner: east 12 m, then north 12 m, two overlapping corridors; the
    junction free (in their overlap) or held at the corner point."""
    area = Box(-2, 16, -2, 16)
    problem = RouteProblem.through([[0.0, 0.0], [12.0, 0.0], [12.0, 12.0]],
                                   (Box(-1, 14, -1, 3), Box(9, 14, -1, 14)), area=area,
                                   start_heading=0.0, goal_heading=math.pi / 2,
                                   limits=Limits(), vessel=KINGFISHER, objective=objective,
                                   formulation=formulation)
    if free:
        segments = (replace(problem.segments[0], end_fixed=False), problem.segments[1])
        problem = replace(problem, segments=segments)
    return problem


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_a_free_junction_moves_into_the_overlap_and_costs_less(objective) -> None:
    held = solve_joint(_corner(objective, free=False))
    free = solve_joint(_corner(objective))
    junction = free.trajectory.segments[0].x[-1, :2]
    assert Box(9, 14, -1, 3).contains(junction, 1e-6)  # in both corridors
    assert np.linalg.norm(junction - (12.0, 0.0)) > 0.5  # it cut the corner
    assert free.cost < 0.98 * held.cost


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_the_asvtraj_objective_recomputes_from_the_knots(objective) -> None:
    problem = _corner(objective)
    back = solve_joint(problem)
    assert back.cost == pytest.approx(objective_value(back.trajectory, problem), rel=1e-6)
    assert back.cost == pytest.approx(_objective_by_hand(back.trajectory, problem), rel=1e-6)


def _objective_by_hand(trajectory, problem) -> float:
    """The objective of asvtraj.backend.problem's docstring, written out again here in numpy
    (the package evaluates its one definition, asvtraj.backend.costs, on numbers)."""
    total = 0.0
    for seg in trajectory.segments:
        effort = (seg.tau ** 2).sum(axis=1)
        running = effort if problem.objective == "min_control" \
            else (seg.nu_dot ** 2).sum(axis=1)
        if problem.formulation == "asvtraj":
            if problem.objective == "min_acceleration":
                running = running + problem.thrust_weight * effort
            r = seg.x[:, 5]
            turning = np.sqrt(r * r + 0.01 ** 2) - 0.01  # |r|, smoothed by 0.01 rad/s
            running = running + problem.weight * problem.turn_s * turning
            h = np.diff(seg.t)
            rate = float(((np.diff(seg.F, axis=0) ** 2).sum(axis=1) / h).sum())
            time_term = seg.duration + problem.thrust_rate_s * rate
        else:
            time_term = seg.duration ** 3 / 3.0
        total += float(np.trapezoid(running, seg.t)) + problem.weight * time_term
    return total


def test_cutting_a_leg_in_two_leaves_the_asvtraj_cost_but_not_the_papers() -> None:
    """The same 30 m straight run, as one segment or as two meeting freely in one box: the
    asvtraj time term is the total time, the paper's the sum of t_i^3 / 3."""
    def run(formulation: str, pieces: int):
        area = Box(-5, 35, -10, 10)
        points = np.column_stack([np.linspace(0, 30, pieces + 1), np.zeros(pieces + 1)])
        problem = RouteProblem.through(points, (area,) * pieces, area=area, start_heading=0.0,
                                       goal_heading=0.0, limits=Limits(segment_time_max=60),
                                       vessel=KINGFISHER, formulation=formulation)
        if pieces > 1:  # the junction free
            problem = replace(problem, segments=(replace(problem.segments[0],
                                                         end_fixed=False),
                                                 *problem.segments[1:]))
        return solve_joint(problem)

    ours = [run("asvtraj", k) for k in (1, 2)]
    papers = [run("paper", k) for k in (1, 2)]
    assert ours[1].cost == pytest.approx(ours[0].cost, rel=0.01)
    assert ours[1].trajectory.duration == pytest.approx(ours[0].trajectory.duration, rel=0.01)
    # The paper's: two half segments cost a quarter of the time term, so it sails slower.
    assert papers[1].trajectory.duration > 1.1 * papers[0].trajectory.duration


def test_the_goal_heading_is_met_without_an_extra_turn() -> None:
    """The goal says 360 deg: the plan arrives heading east as it sailed, not after a full
    turn."""
    area = Box(-5, 35, -10, 10)
    problem = RouteProblem.through([[0.0, 0.0], [30.0, 0.0]], (area,), area=area,
                                   start_heading=0.0, goal_heading=2 * math.pi,
                                   limits=Limits(), vessel=KINGFISHER, formulation="asvtraj")
    seg = solve_joint(problem).trajectory.segments[0]
    assert abs(seg.x[-1, 2]) < 1e-6
    assert np.abs(seg.x[:, 2]).max() < math.radians(5)


def test_a_long_route_solves_its_straying_segments_again_on_their_own(monkeypatch) -> None:
    """From LOCAL_REFINE_KNOTS knots a straying segment is solved again alone, between the
    answer's states and thrusts at its ends and in its own time: it strays less, and the
    other segment, the junction and every time stay as they were."""
    monkeypatch.setattr(strategies, "LOCAL_REFINE_KNOTS", 0)
    problem = _corner("min_control")
    coarse = replace(problem, segments=(replace(problem.segments[0], intervals=8),
                                        problem.segments[1]))
    first = solve_joint(coarse, refined=False)
    hydro = Hydro.of(KINGFISHER)
    drift = [forward_drift(seg, hydro, "fossen")[0] for seg in first.trajectory.segments]
    assert drift[0] > REFINE_DRIFT >= drift[1]
    fine = refine(coarse, first)
    (old, new), (kept, same) = zip(first.trajectory.segments, fine.trajectory.segments,
                                   strict=True)
    assert len(new.t) - 1 > 8 and forward_drift(new, hydro, "fossen")[0] < REFINE_DRIFT
    assert np.array_equal(same.x, kept.x) and np.array_equal(same.t, kept.t)
    assert new.t[0] == old.t[0] and new.t[-1] == pytest.approx(old.t[-1], abs=1e-9)
    for i in (0, -1):
        assert np.allclose(new.x[i], old.x[i], atol=1e-9)
        assert np.allclose(new.F[i], old.F[i], atol=1e-9)
    assert [s.index for s in fine.solves] == [0, 1]  # the joint solve, then segment 1 alone
    assert math.isfinite(fine.cost) and fine.cost != first.cost
    # Four intervals stray 17 cm: pinned at both ends the segment does not solve, and the
    # whole route is solved again instead (a second joint solve, the junction free).
    rough = replace(coarse, segments=(replace(coarse.segments[0], intervals=4),
                                      coarse.segments[1]))
    fine = refine(rough, solve_joint(rough, refined=False))
    assert [s.index for s in fine.solves][:2] == [0, 0]
    assert max(forward_drift(seg, hydro, "fossen")[0]
               for seg in fine.trajectory.segments) < REFINE_DRIFT


def test_asvtraj_plans_sail_ahead() -> None:
    """Backing into the goal would be cheaper than slowing down in time; the asvtraj
    formulation holds surge >= 0 (the paper's allows its -0.1 m/s)."""
    for objective in ("min_control", "min_acceleration"):
        back = solve_joint(_corner(objective))
        for seg in back.trajectory.segments:
            assert seg.x[:, 3].min() >= -1e-9


def test_a_segment_that_strays_is_refined_until_it_does_not() -> None:
    """Four intervals for a 12 m leg and the turn: the forward simulation strays, and the
    back-end refines that segment and solves again."""
    problem = _corner("min_control")
    coarse = replace(problem, segments=tuple(replace(s, intervals=4) for s in problem.segments))
    first = solve_joint(coarse, refined=False)
    drift = [forward_drift(seg, Hydro.of(KINGFISHER), "fossen")[0]
             for seg in first.trajectory.segments]
    assert max(drift) > REFINE_DRIFT
    fine = refine(coarse, first)
    assert len(fine.solves) > len(first.solves)
    assert max(len(seg.t) - 1 for seg in fine.trajectory.segments) > 4
    assert max(forward_drift(seg, Hydro.of(KINGFISHER), "fossen")[0]
               for seg in fine.trajectory.segments) < max(drift)


def test_a_large_nlp_is_stopped_by_its_iterations_not_the_small_maps_clock() -> None:
    """The CPU and wall-clock limits stay the options' own for an NLP whose iteration limit
    fits in them at CPU_S_PER_KNOT_ITERATION, and grow with the knots beyond that, the wall
    clock in proportion (Chelsea Piers' joint NLP, 1,691 knots, ran out of its 60 s at 201
    of its 400 iterations)."""
    from asvtraj.backend.solve import CPU_S_PER_KNOT_ITERATION, DEFAULT_SETTINGS

    settings = DEFAULT_SETTINGS
    cpu = settings.options["ipopt.max_cpu_time"]
    wall = settings.options["ipopt.max_wall_time"]
    assert settings.for_segments(1, 201)["ipopt.max_cpu_time"] == cpu
    small = settings.for_segments(8, 113)
    assert (small["ipopt.max_cpu_time"], small["ipopt.max_wall_time"]) == (cpu, wall)
    large = settings.for_segments(233, 1691)
    need = settings.max_iter_multi * 1691 * CPU_S_PER_KNOT_ITERATION
    assert large["ipopt.max_iter"] == settings.max_iter_multi
    assert large["ipopt.max_cpu_time"] == pytest.approx(need) and need > cpu
    assert large["ipopt.max_wall_time"] == pytest.approx(need * wall / cpu)
    assert settings.options["ipopt.max_cpu_time"] == cpu  # the settings themselves unchanged

"""Initial guesses for Ipopt: straight lines between the segments' ends, or a guess that
follows the whole route at a cruise speed, slowing round bends and into the goal
(casadi/casadi#3288: Ipopt's robustness depends on the guess).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.layout import Nlp, Window
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import Limits
from asvtraj.scenario.vessel import Vessel

Array = NDArray[np.float64]


def unwrap_near(angle: float, reference: float) -> float:
    """``angle`` plus the multiple of 2 pi that brings it nearest ``reference``."""
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


def straight_guess(nlp: Nlp, window: Window, waypoints: Array, limits: Limits,
                   vessel: Vessel, speed_share: float) -> Array:
    """Straight lines at ``speed_share`` of the surge limit from each segment's start to its
    end on the route (``waypoints``, (S, 2)): the initial guess."""
    S = nlp.shape.segments  # noqa: N806
    v, lim, e = vessel, limits, window
    cruise = max(0.05, speed_share * lim.surge[1])
    X = np.zeros((nlp.knots, 6))  # noqa: N806
    F = np.zeros((nlp.knots, 2))  # noqa: N806
    T = np.zeros(S)  # noqa: N806
    here = e.start_state[:2]
    heading = float(e.start_state[2])
    X[0] = e.start_state
    F[0] = e.start_thrust
    first = nlp.layout.offsets
    for s in range(S):
        n = nlp.shape.intervals[s]
        end = waypoints[s]
        d = end - here
        dist = float(np.hypot(*d))
        if dist > 1e-9:
            heading = unwrap_near(math.atan2(d[1], d[0]), heading)
        surge = lim.surge[1]
        held = e.headings[s] if s < len(e.headings) else None
        if held is not None:  # a berth leg: the held heading (astern if the leg is behind it)
            heading = 0.5 * (held[0] + held[1])
            if dist > 1e-9 and d @ (math.cos(heading), math.sin(heading)) < 0.0:
                surge = lim.surge[0]
        speed = max(0.05, min(cruise, abs(surge)))
        T[s] = float(np.clip(dist / speed + 1.0, 1.0, lim.segment_time_max))
        for j in range(1, n + 1):
            k = first[s] + j
            X[k, :2] = here + (j / n) * d
            X[k, 2] = heading
            X[k, 3] = math.copysign(min(dist / T[s], abs(surge)), surge)
            F[k] = 0.5 * v.damping[0] * X[k, 3]
            if v.quadratic_damping[0]:  # the quadratic drag's share too
                F[k] += 0.5 * v.quadratic_damping[0] * abs(X[k, 3]) * X[k, 3]
        here = end
    if e.goal_heading is not None:
        X[-1, 2] = e.goal_heading
        X[-1, 3:] = e.goal_velocity
        F[-1] = e.goal_thrust
    return nlp.pack(X, F, T)


GUESS_ACCEL = 0.2  # m/s^2: the route-following guess speeds up and slows down at this rate
GUESS_BLEND = 1.0  # m: over this distance the guess turns from the start heading to the route's


def route_guess(nlp: Nlp, window: Window, path: Array, ends: Array, limits: Limits,
                vessel: Vessel, speed: float, at_rest_end: bool,
                clock: tuple[Array, Array] | None = None) -> Array:
    """An initial guess that follows the route: positions along the polyline ``path`` ((M, 2),
    from the window's start), each segment ending at arc length ``ends[s]``; the heading along
    the route (smoothed over corners, blended from the start's heading and into the goal's);
    a speed that rises from the start state's at :data:`GUESS_ACCEL` to ``speed`` and, with
    ``at_rest_end``, falls to rest at the end; yaw rate and thrusts from that motion. With
    ``clock`` (arc lengths and the times the boat passes them: the front-end's timing among
    other vessels) the knots keep that timing instead, and the speed follows from it."""
    p = np.asarray(path, dtype=float)
    cum = arc_lengths(p)
    total = float(cum[-1])

    def at(s: Array) -> Array:
        s = np.clip(s, 0.0, total)
        return np.column_stack([np.interp(s, cum, p[:, 0]), np.interp(s, cum, p[:, 1])])

    # Arc length of every knot, spread evenly within each segment.
    first = nlp.layout.offsets
    s_knot = np.zeros(nlp.knots)
    begin = 0.0
    for s in range(nlp.shape.segments):
        n = nlp.shape.intervals[s]
        s_knot[first[s]:first[s + 1] + 1] = np.linspace(begin, ends[s], n + 1)
        begin = ends[s]
    # Heading: the route's direction smoothed over +-GUESS_BLEND, unwrapped from the start's.
    ahead, behind = at(s_knot + GUESS_BLEND), at(s_knot - GUESS_BLEND)
    direction = np.arctan2(ahead[:, 1] - behind[:, 1], ahead[:, 0] - behind[:, 0])
    psi = np.unwrap(np.concatenate([[window.start_state[2]], direction]))[1:]
    # Speed along the route: from the start state's, capped, to rest at the end, and slow
    # enough round a bend to turn with it at half the yaw-rate limit.
    v0 = float(np.hypot(window.start_state[3], window.start_state[4]))
    speed = max(min(speed, limits.surge[1]), 0.05)
    ramp_in = np.sqrt(v0 * v0 + 2.0 * GUESS_ACCEL * s_knot)
    ramp_out = np.sqrt(2.0 * GUESS_ACCEL * (total - s_knot)) if at_rest_end else np.inf
    bend = np.abs(np.gradient(psi, s_knot)) if len(s_knot) > 1 else np.zeros_like(psi)
    turning = 0.5 * min(abs(limits.yaw_rate[0]), abs(limits.yaw_rate[1]))
    along = np.minimum.reduce([ramp_in, np.broadcast_to(ramp_out, s_knot.shape),
                               turning / np.maximum(bend, 1e-9), np.full_like(s_knot, speed)])
    along = np.maximum(along, 0.02)
    # Times: the arc over the mean of the speeds at an interval's ends.
    ds = np.diff(s_knot)
    dt = np.where(ds > 0.0, 2.0 * ds / (along[:-1] + along[1:]), 0.0)
    if clock is not None:  # the schedule's timing, and the speeds it implies
        timed = np.interp(s_knot, clock[0], clock[1])
        dt = np.maximum(np.diff(timed), 1e-3)
        pace = np.minimum(ds / dt, limits.surge[1])
        along = np.concatenate([[v0], 0.5 * (pace[:-1] + pace[1:]),
                                [0.0 if at_rest_end else pace[-1]]])
    t = np.concatenate([[0.0], np.cumsum(dt)])
    T = np.array([max(t[first[s + 1]] - t[first[s]], 0.05)  # noqa: N806
                  for s in range(nlp.shape.segments)])
    T = np.minimum(T, limits.segment_time_max)  # noqa: N806
    psi0 = float(window.start_state[2])
    psi = psi + (psi0 - psi[0]) * np.exp(-s_knot / GUESS_BLEND)
    u = along.copy()
    for s, held in enumerate(window.headings):
        if held is not None:  # a berth leg holds its heading, and may run astern
            ks = slice(first[s], first[s + 1] + 1)
            centre = 0.5 * (held[0] + held[1])
            step = at(s_knot[ks] + 1e-3) - at(s_knot[ks])
            astern = float(np.sum(step @ (math.cos(centre), math.sin(centre)))) < 0.0
            psi[ks] = centre
            u[ks] = -np.minimum(along[ks], abs(limits.surge[0])) if astern else along[ks]
    if window.goal_heading is not None:
        tail = np.exp(-(total - s_knot) / GUESS_BLEND)
        psi = psi + (window.goal_heading - psi[-1]) * tail
        u[-1] = 0.0
    r = np.gradient(psi, t) if len(t) > 1 else np.zeros_like(psi)
    r = np.clip(r, limits.yaw_rate[0], limits.yaw_rate[1])
    v = np.zeros_like(u)
    if window.environment is not None:  # the same motion over ground, through the water
        cu, cv = np.cos(psi), np.sin(psi)
        east, north = window.environment[0], window.environment[1]
        u, v = u - (cu * east + cv * north), cv * east - cu * north
    X = np.column_stack([at(s_knot), psi, u, v, r])  # noqa: N806
    X[0] = window.start_state
    accel = np.gradient(u, t) if len(t) > 1 else np.zeros_like(u)
    qu, _, qr = vessel.quadratic_damping
    tau_u = vessel.damping[0] * u + vessel.mass * accel
    tau_r = vessel.damping[2] * r
    if qu or qr:  # the quadratic drag too (with none, the linear guesses exactly as before)
        tau_u = tau_u + qu * np.abs(u) * u
        tau_r = tau_r + qr * np.abs(r) * r
    F = np.clip(np.column_stack([0.5 * (tau_u + tau_r / vessel.half_beam_b),  # noqa: N806
                                 0.5 * (tau_u - tau_r / vessel.half_beam_b)]),
                vessel.thrust_min, vessel.thrust_max)
    F[0] = window.start_thrust
    if window.goal_heading is not None:
        X[-1, 2], X[-1, 3:], F[-1] = window.goal_heading, window.goal_velocity, \
            window.goal_thrust
    return nlp.pack(X, F, T)

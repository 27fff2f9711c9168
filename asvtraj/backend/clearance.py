"""The traffic clearance rows of the collocation NLP (:mod:`asvtraj.backend.families`,
*traffic clearance*): at every knot near another vessel, own centre's distance to the stadium
covering that vessel's domain at the knot's time, less what the two can close before the
next knot, so that the distance holds between knots too.

Every row is continuous in the NLP's variables, and smooth where it binds: a junction's
longer interval is held as two rows rather than a maximum, and a vessel's stadium turning at
its track's knots as the least of its legs' stadiums, each faded in or out over
:data:`TURN_BLEND_S` (:func:`turned_clearance`). A kink or a jump in a binding row leaves
Ipopt cycling about it: Chelsea Piers' joint NLP (233 segments, 1,690 intervals, a ferry's
and a tug's domains) ran thousands of iterations at a dual infeasibility of 1e-5 with them,
and converges in about 120 without.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from asvtraj.backend.layout import Shape, TrafficTerm


def traffic_clearance(shape: Shape, X: ca.SX, tk: ca.SX, hk: ca.SX,  # noqa: N803
                      p: dict[str, ca.SX] | None = None,
                      junctions: tuple[tuple[int, ...], ca.SX] | None = None
                      ) -> tuple[ca.SX, tuple[int, ...]]:
    """(1, rows) and each row's knot: at every knot near a vessel (all knots, or
    ``shape.traffic_knots``), own centre's distance to the centre line of the stadium
    covering each vessel's footprint at the knot's time (one row: the distance to a segment
    is smooth outside it), less the term's reach and half the most the two can close
    in the knot's interval ``hk``, (own speed + the vessel's) h / 2: then the distance
    holds between knots too, since it changes no faster than that
    (:class:`~asvtraj.backend.layout.TrafficTerm`). A junction knot of ``junctions``
    (:meth:`~asvtraj.backend.transcript.Transcript.junction_steps`), between two segments'
    intervals of different lengths, holds a second row for the interval before it, after
    the knots' rows: together the longer of its two intervals, smoothly. Knot times follow
    the segment times, so the boat may pass later or sooner; a track's position is piecewise
    linear in time, written as ramps (exact, continuous), its direction changing at the
    track's knots."""
    rows, at = [], []
    extra: list[ca.SX] = []
    extra_at: list[int] = []
    junction_knots, junction_steps = junctions if junctions is not None else ((), None)
    for i, term in enumerate(shape.traffic):
        near = list(range(X.size2())) if shape.traffic_knots is None else \
            list(shape.traffic_knots[i])
        if not near:
            continue
        cx: float | ca.SX
        cy: float | ca.SX
        speed: float | ca.SX
        if term.parametric:  # constant velocity, its numbers parameters
            assert p is not None
            x0, y0, t0, vx, vy, cx, cy, speed = (p[f"vessel_{i}"][j] for j in range(8))
            px, py = x0 + vx * (tk - t0), y0 + vy * (tk - t0)
        else:
            k = np.asarray(term.knots, dtype=float)
            legs = np.diff(k[:, 1:], axis=0) / np.diff(k[:, 0])[:, None]
            px = k[0, 1] + legs[0, 0] * (tk - k[0, 0])
            py = k[0, 2] + legs[0, 1] * (tk - k[0, 0])
            cx, cy = term.directions[0]
            for j in range(1, len(legs)):
                ramp = ca.fmax(tk - k[j, 0], 0.0)
                px, py = px + (legs[j, 0] - legs[j - 1, 0]) * ramp, \
                    py + (legs[j, 1] - legs[j - 1, 1]) * ramp
                after = tk >= k[j, 0]
                cx = ca.if_else(after, term.directions[j][0], cx)
                cy = ca.if_else(after, term.directions[j][1], cy)
            speed = term.speed
        closing = 0.5 * (shape.own_speed + speed)
        if not term.parametric and len(set(term.directions)) > 1:
            # A course change at a track's knot turns the stadium at once: blended over
            # TURN_BLEND_S (see turned_clearance) so that the row stays continuous in time.
            distance = turned_clearance(term, X[0, near], X[1, near], px[near], py[near],
                                        tk[near])
        else:
            if term.offset != (0.0, 0.0):  # the domain's stadium, ahead of and to port of it
                ox, oy = term.offset
                px, py = px + ox * cx - oy * cy, py + ox * cy + oy * cx
            cx, cy = (c[near] if isinstance(c, ca.SX) and c.numel() > 1 else c
                      for c in (cx, cy))
            rx, ry = X[0, near] - px[near], X[1, near] - py[near]
            along = ca.fmin(ca.fmax(rx * cx + ry * cy, -term.half_length), term.half_length)
            dx, dy = rx - along * cx, ry - along * cy
            distance = ca.sqrt(dx * dx + dy * dy + 1e-6)
        rows.append(distance - term.reach - closing * hk[near])
        at += near
        column = {knot: c for c, knot in enumerate(near)}
        for j, knot in enumerate(junction_knots):
            if knot in column:
                assert junction_steps is not None  # (given with the knots)
                extra.append(distance[column[knot]] - term.reach
                             - closing * junction_steps[j])
                extra_at.append(knot)
    rows += extra
    at += extra_at
    return (ca.horzcat(*rows) if rows else ca.SX(1, 0)), tuple(at)


TURN_BLEND_S = 10.0  # s over which the stadium of a leg a vessel has left (or not yet
# joined) fades out (in), see turned_clearance


def turned_clearance(term: TrafficTerm, x: ca.SX, y: ca.SX, px: ca.SX, py: ca.SX,
                     tk: ca.SX) -> ca.SX:
    """Own centre's (``x``, ``y``, at knot times ``tk``) distance to the centre line of the
    stadium of a vessel on a timed track whose course changes at its knots (its centre at
    ``px``, ``py``), continuous in time.

    The vessel's footprint, and so its domain's stadium, turns at once at a track's knot
    (the verification's model, :mod:`asvtraj.scenario.tracks`): a long domain's stadium
    then jumps, its ends by tens of metres (a 25 m tug's, turning 22 deg, by 20 m), and a
    row that jumps with the knot's time leaves Ipopt wandering about a knot that sits at
    the jump (Chelsea Piers: 515 iterations of its joint NLP with the jump, 208 without).
    So the row is the least of the distances to each leg's stadium (its direction's), each
    raised by ``M`` times how far, in :data:`TURN_BLEND_S`, the knot's time lies outside
    its leg (``M`` more than any two of them differ by: twice the farthest the stadium's
    centre line reaches from the vessel's centre). At a leg's own times, more than
    :data:`TURN_BLEND_S` from a course change, that is its distance exactly, as before;
    nearer, it keeps out of the stadium the vessel turns from and the one it turns to
    (both, at the knot itself). It is never more than the distance to the stadium of the
    leg in force (what the verification measures), and it is continuous."""
    knots = np.asarray(term.knots, dtype=float)[:, 0]
    ox, oy = term.offset
    big = 2.0 * math.hypot(abs(ox) + term.half_length, abs(oy)) + 1.0
    last = len(term.directions) - 1
    row: ca.SX | None = None
    for j, (cx, cy) in enumerate(term.directions):
        rx, ry = x - (px + ox * cx - oy * cy), y - (py + ox * cy + oy * cx)
        along = ca.fmin(ca.fmax(rx * cx + ry * cy, -term.half_length), term.half_length)
        dx, dy = rx - along * cx, ry - along * cy
        d = ca.sqrt(dx * dx + dy * dy + 1e-6)
        outside = 0.0
        if j > 0:  # before this leg begins
            outside = outside + ca.fmin(ca.fmax((knots[j] - tk) / TURN_BLEND_S, 0.0), 1.0)
        if j < last:  # after it ends
            outside = outside + ca.fmin(ca.fmax((tk - knots[j + 1]) / TURN_BLEND_S, 0.0),
                                        1.0)
        d = d + big * outside
        row = d if row is None else ca.fmin(row, d)
    assert row is not None  # a timed track has legs
    return row

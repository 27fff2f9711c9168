"""Every tolerance and allowance the planner and its checks share, each in one place with the
reason for its size. Lengths in metres, angles in radians.

Two kinds live here. *Allowances* are kept by the planner so that what it guarantees at the
collocation knots still holds between them. *Tolerances* are what the independent
verification (:mod:`asvtraj.check.verify`) forgives, each matched to the allowance that covers it.
"""

from __future__ import annotations

import math

# -- allowances the planner keeps -------------------------------------------------------------

# The centre's excursion between collocation knots, where only the knots are held to the
# corridor: at most |f_k+1 - f_k| h / 8 for the trapezoid's quadratic states (a few mm at the
# default 40 intervals). Corridors and the planner keep this much more clearance.
DISCRETISATION_ALLOWANCE = 0.01
# The hull's corners are not polynomial in time, so the back-end holds them this far inside
# the area at the knots, which covers their bulge between knots in practice.
HULL_AREA_ALLOWANCE = 0.02
# A berth leg's corridor keeps the hull this far inside the area, beyond the back-end's own
# HULL_AREA_ALLOWANCE, which it must meet at the berth leg's fixed end.
BERTH_AREA_ALLOWANCE = 0.03
# A berth leg's corridor is tested for headings this much beyond the bound the back-end holds
# at the knots (the heading's bulge between knots).
BERTH_HEADING_SLACK = math.radians(1.0)

# -- what the verification forgives -----------------------------------------------------------

BOUND_TOL = 1e-3  # m/s, rad/s, N, m (area): what interpolation between knots may add to a bound
CORRIDOR_TOL = DISCRETISATION_ALLOWANCE  # the corridors keep this much more clearance
GOAL_TOL = 1e-3  # m and rad: the goal is met at the last knot to this
HEADING_TOL = BERTH_HEADING_SLACK  # a berth leg's heading between knots
DRIFT_LIMIT = 0.10  # m; a plan whose forward simulation strays further is not trusted
# Written out (trajectory.csv, summary.json), a value smaller than this is a zero that the
# arithmetic left a trace of (3.7e-17, -0): it is written as 0.
PRINTED_ZERO = 1e-12

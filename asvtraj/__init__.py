"""asvtraj: collision-free trajectory planning for twin-thruster autonomous surface vehicles.

Implements and extends Wen, Yan, Yang, Liu and Gu, "Collision-free Trajectory Planning for
Autonomous Surface Vehicle": an RRT* front-end, axis-aligned sailing corridors, and
trapezoidal direct collocation solved with Ipopt through CasADi. Data flows one way:
scenario -> world -> frontend (rrtstar, waypoints, corridors, berths) -> backend (problem,
transcription, solve) -> verify -> report.
"""

__version__ = "0.1.0"

# The paper's map with the paper's own waypoints and sailing corridors (Sec. V-B), so the
# back-end runs exactly as published. The corridors bound the vessel's centre point, as in
# the paper; missing sides are the area's edges.
# The cylinder is not given by the paper: centre (13, 12), radius 2 (see paper.yaml).
name: paper_fixed
area: {x: [0, 20], y: [0, 20]}
vessel: kingfisher_paper  # the paper's own model: linear damping alone (see docs/scenario.md, "Vessels")
start: {x: 2, y: 15, heading_deg: 0}
goal: {x: 18, y: 1, heading_deg: 0}
obstacles:
  - {type: cuboid, center: [4.7, 8], size: [5, 4], yaw_deg: 0}
  - {type: cuboid, center: [15, 6], size: [5, 4], yaw_deg: 0}
  - {type: cylinder, center: [13, 12], radius: 2}
limits:
  surge: [-0.1, 1.7]
  sway: [-1.0, 1.0]
  yaw_rate_deg: [-30, 30]
  segment_time_max: 35
waypoints: [[8, 10], [10, 5], [12, 3]]
corridors:
  - {x_max: 11, y_min: 10}
  - {x_min: 7.2, x_max: 12.5}
  - {x_min: 7.2, x_max: 12.5}
  - {y_max: 4}
objective: min_control
# The paper's own back-end: segment after segment (its Algorithm 2), its objectives with the
# per-segment time term lambda t_i^3 / 3 (asvtraj's defaults are the joint mode and the
# asvtraj formulation, see docs/algorithms.md).
optimizer: {mode: sequential, formulation: paper}

# The paper's map (Wen et al., Sec. V-A): a 20 x 20 m area, two 5 x 4 m cuboids and a cylinder.
# The paper does not give the cylinder. We put it at centre (13, 12) with radius 2: its
# leftmost point is then x = 11, the first sailing corridor's x_max = 11 in the paper.
# The front-end (RRT*) picks the waypoints and corridors; see paper_fixed.yaml for the
# paper's own.
name: paper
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
planner: {seed: 0}
objective: min_control

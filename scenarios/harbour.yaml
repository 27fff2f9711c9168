# A 50 x 30 m harbour, harbour-like: a quay wall along the west with a pier, the boat moored
# 0.6 m off the pier's south side, a boat moored on
# the pier's north side, a barge lying at an angle, a breakwater from the south shore, two
# buoys, and a current of 0.15 m/s to the south-east with a 1.5 N wind. The goal lies behind
# the breakwater, to the east.
name: harbour
area: {x: [0, 50], y: [0, 30]}
vessel: kingfisher
start: {x: 12, y: 17.9, heading_deg: 0}   # the hull 0.61 m off the pier
goal: {x: 45, y: 4, heading_deg: 0}
obstacles:
  - {type: cuboid, center: [2, 15], size: [4, 30]}       # the quay wall
  - {type: cuboid, center: [12, 20], size: [16, 2]}      # the pier
  - {type: cuboid, center: [10, 22.6], size: [6, 2.4]}   # a boat moored north of it
  - {type: cuboid, center: [30, 20], size: [10, 3], yaw_deg: 20}  # a barge
  - {type: cuboid, center: [30, 6], size: [2, 12]}       # the breakwater
  - {type: cylinder, center: [38, 12], radius: 0.5}      # buoys
  - {type: cylinder, center: [24, 10], radius: 0.5}
environment:
  current: {speed: 0.15, direction_deg: -45}
  wind: {force: 1.5, direction_deg: 200}
objective: min_control
planner: {seed: 0}

# A 60 x 40 m marina, harbour-like: a quay along the north with four piers, boats moored
# alongside, a breakwater to the south with its entrance in the east, two mooring buoys,
# a 0.2 m/s current to the north and a 2 N wind to the east. The boat leaves a berth between
# the first two piers, bow out (south), and sails out through the entrance.
name: marina
area: {x: [0, 60], y: [0, 40]}
vessel: kingfisher
start: {x: 18.5, y: 31, heading_deg: -90}
goal: {x: 54, y: 2.5, heading_deg: 0}
obstacles:
  - {type: cuboid, center: [30, 38], size: [60, 4]}    # the quay
  - {type: cuboid, center: [12, 28], size: [2, 16]}    # pier 1
  - {type: cuboid, center: [24, 28], size: [2, 16]}    # pier 2
  - {type: cuboid, center: [36, 28], size: [2, 16]}    # pier 3
  - {type: cuboid, center: [48, 28], size: [2, 16]}    # pier 4
  - {type: cuboid, center: [14.5, 30], size: [2.5, 7]}  # moored boats
  - {type: cuboid, center: [21.5, 27], size: [2.5, 7]}
  - {type: cuboid, center: [33.5, 29], size: [2.5, 8]}
  - {type: cuboid, center: [38.5, 25], size: [2.5, 6]}
  - {type: cuboid, center: [45.5, 30], size: [2.5, 7]}
  - {type: cuboid, center: [22, 5], size: [44, 2]}     # the breakwater
  - {type: cylinder, center: [30, 13], radius: 0.6}    # mooring buoys
  - {type: cylinder, center: [52, 14], radius: 0.8}
environment:
  current: {speed: 0.2, direction_deg: 90}
  wind: {force: 2, direction_deg: 0}
objective: min_control
planner: {seed: 0}

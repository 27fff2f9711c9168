name: quickstart                            # the output folder's name
area: {x: [0, 40], y: [0, 20]}              # the water, m: x east, y north
start: {x: 3, y: 10, heading_deg: 0}        # heading: degrees anticlockwise from east
goal: {x: 37, y: 10, heading_deg: 0}
obstacles:
  - {type: cylinder, center: [14, 10], radius: 2}                # a mooring buoy
  - {type: cuboid, center: [24, 17], size: [3, 6], yaw_deg: 0}   # a jetty
traffic:                                    # another boat, at constant velocity
  - {name: launch, x: 30, y: 1, heading_deg: 90, speed: 0.3, length: 4, width: 1.8}

# A geographic scenario: the local frame is the east-north-up plane at the origin (x east,
# y north, metres); start and goal in WGS84, the marina's quay, piers, pontoons, jetty,
# breakwater and buoys from a GeoJSON file (a made-up layout, not a surveyed place).
# Leaves a U-shaped pontoon basin bow-out, rounds an L-shaped pier, ends west of it.
name: geo_marina
origin: {lat: 60.0, lon: 5.0}
area: {x: [0, 80], y: [0, 60]}
start: {lat: 60.00017951, lon: 5.0008423, heading_deg: 90}   # (47, 20) in the basin
goal: {lat: 60.00039493, lon: 5.00014337, heading_deg: 180}  # (8, 44)
obstacles_from: [geo_marina.geojson]
obstacles:
  - {type: polygon, points: [[66, 40], [72, 40], [72, 43], [66, 43]]}   # a moored barge
environment:
  current: {speed: 0.1, direction_deg: 200}

# Chelsea Piers (chelsea_piers.yaml: NYC's official shoreline and piers, the Hudson's ebb as
# 0.2 m/s to the south) with traffic: a 40 m ferry that waits off the New Jersey shore, then
# crosses the river to the piers just as the boat comes up past them and turns south, and a
# 25 m tug coming down the river over the boat's way at 1.5 m/s. Timed tracks, t in s from
# the departure (docs/algorithms.md, "Traffic and the COLREGs").
name: chelsea_traffic
origin: {lat: 40.7425, lon: -74.0140}
area: {x: [0, 548], y: [0, 777]}
start: {lat: 40.7449, lon: -74.0100, heading_deg: 180}
goal: {lat: 40.7482, lon: -74.0100, heading_deg: 0}
obstacles_from: [chelsea_piers.geojson]
environment:
  current: {speed: 0.2, direction_deg: -90}
traffic:
  - name: ferry
    length: 40
    width: 10
    track: [{t: 0, x: 5, y: 380}, {t: 380, x: 5, y: 520}, {t: 480, x: 200, y: 462},
            {t: 600, x: 210, y: 300}]
  - {name: tug, x: 195, y: 777, heading_deg: -90, speed: 1.5, length: 25, width: 8}

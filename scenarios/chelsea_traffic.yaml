# Chelsea Piers (chelsea_piers.yaml: NYC's official shoreline and piers, the Hudson's ebb as
# 0.2 m/s to the south) with traffic: a 40 m ferry that waits off the New Jersey shore, then
# crosses the river into a slip between the piers just as the boat comes up past the pier
# heads (it berths there), and a 25 m tug coming down the river at 1.5 m/s across the mouth
# of the boat's slip as the boat leaves it, then bearing away south-west clear of the piers.
# Both are give-way crossings for the boat. Timed tracks, t in s from the departure
# (docs/algorithms.md, "Traffic and the COLREGs"); both hulls stay in the water all the way
# (asvtraj validate warns of a vessel whose predicted hull runs over a pier or the shore).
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
    track: [{t: 0, x: 5, y: 380}, {t: 380, x: 5, y: 520}, {t: 540, x: 200, y: 526},
            {t: 640, x: 320, y: 526}, {t: 720, x: 320, y: 526}]
  - name: tug
    length: 25
    width: 8
    track: [{t: 0, x: 170, y: 620}, {t: 250, x: 170, y: 245}, {t: 322, x: 130, y: 145}]

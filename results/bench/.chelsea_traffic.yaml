# A real harbour: the Hudson River at Chelsea Piers, Manhattan (Piers 59-62 and the Chelsea
# Piers marina). The shoreline and piers are New York City's official borough boundary,
# clipped to the shoreline at mean high tide (NYC Department of City Planning, release 16A;
# attribution and licence in chelsea_piers.geojson). The boat leaves the marina's slip
# beside the finger piers and berths in the slip two piers to the north. The Hudson's ebb
# is stated as a 0.2 m/s current to the south.
name: chelsea_piers
origin: {lat: 40.7425, lon: -74.0140}
area: {x: [0, 548], y: [0, 777]}
start: {lat: 40.7449, lon: -74.0100, heading_deg: 180}
goal: {lat: 40.7482, lon: -74.0100, heading_deg: 0}
obstacles_from: [/work/main/scenarios/chelsea_piers.geojson]
environment:
  current: {speed: 0.2, direction_deg: -90}

traffic:
  - name: ferry
    length: 40
    width: 10
    track: [{t: 0, x: 0, y: 520}, {t: 90, x: 230, y: 440}, {t: 200, x: 0, y: 360}]
  - {name: tug, x: 110, y: 777, heading_deg: -90, speed: 1.5, length: 25, width: 8}

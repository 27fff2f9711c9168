name: trondheim_moment
origin: {lat: 63.4385, lon: 10.4000}
area: {x: [-600, 600], y: [500, 1300]}
start: {x: -400, y: 800, heading_deg: 0}
goal: {x: 500, y: 1100, heading_deg: 30}
departure: 2020-01-02T08:40:00Z
traffic_from: ['/work/shared/data/ais/trondheim_case_C43BO.csv']
charts_from: ['/work/shared/data/charts/Trondheim.gdb']

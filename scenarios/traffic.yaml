# Two other vessels on a 60 x 30 m stretch of water (docs/algorithms.md, "Traffic and the COLREGs"):
# a ferry coming head-on down own ship's straight route (pass port to port, having altered to
# starboard) and a launch crossing from starboard (give way: pass astern of it).
name: traffic
area: {x: [0, 60], y: [0, 30]}
start: {x: 5, y: 15, heading_deg: 0}
goal: {x: 55, y: 15, heading_deg: 0}
traffic:
  - {name: ferry, x: 50, y: 15, heading_deg: 180, speed: 0.5, length: 6, width: 2.5}
  - name: launch
    length: 4
    width: 1.8
    track: [{t: 0, x: 30, y: 2}, {t: 60, x: 30, y: 28}]
colregs: {rules: true, safety_distance: null}   # null: own length + 1 m (2.35 m here)

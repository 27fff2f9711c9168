# A made-up harbour channel, 60 x 30 m between two banks, with a marked fairway 16 m wide down
# its middle (COLREGs Rule 9; docs/algorithms.md, "Narrow channels and fairways"). Own ship
# sails the length of it, east; a 10 m workboat, larger than own ship and in the fairway,
# comes the other way on its own starboard side. Own ship keeps to the fairway's starboard
# (south) half, where the back-end holds it, and passes the workboat port to port.
name: fairway
area: {x: [0, 60], y: [0, 30]}
start: {x: 4, y: 15, heading_deg: 0}
goal: {x: 56, y: 15, heading_deg: 0}
obstacles:
  - {type: cuboid, center: [30, 2], size: [60, 4]}     # the south bank
  - {type: cuboid, center: [30, 28], size: [60, 4]}    # the north bank
colregs:
  fairways:
    - {name: channel, polygon: [[0, 7], [60, 7], [60, 23], [0, 23]]}
traffic:
  - {name: workboat, x: 58, y: 19, heading_deg: 180, speed: 0.6, length: 10, width: 3}

# Overtaking in a narrow channel (issue 36, point 4): a 6 x 2.5 m workboat at 0.3 m/s is
# 12 m ahead of own ship in a 14 m wide channel, so close that own ship, sailing off at its
# cruise speed, would be inside the workboat's ship domain (9.9 m ahead of its bow, 6.7 m
# astern, 2.35 m abeam) within seconds. The plan eases off, moves out to the workboat's port
# side and passes it abeam at its domain's distance, for every planner seed (161.4 s);
# following it up the channel schedules 229 s.
#   asvtraj plan scenarios/channel.yaml
name: channel
area: {x: [0, 120], y: [0, 40]}
start: {x: 4, y: 10, heading_deg: 0}
goal: {x: 110, y: 34, heading_deg: 90}
obstacles:
  - {type: cuboid, center: [40, 2], size: [80, 4]}     # the channel's south bank
  - {type: cuboid, center: [36, 25], size: [72, 14]}   # its north bank
  - {type: cuboid, center: [100, 8], size: [40, 16]}   # the quay ahead
traffic:
  - name: workboat
    length: 6
    width: 2.5
    # up the channel at 0.3 m/s, then north out of it past the north bank's end
    track: [{t: 0, x: 16, y: 10}, {t: 200, x: 76, y: 10}, {t: 300, x: 76, y: 40}]

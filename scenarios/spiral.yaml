# A left-turning spiral staircase around a central column: 12 wedge treads of 22 deg (264 deg: a
# full 14-step turn would curl back over the start area on the floor).
# At the walking line (radius inner_radius + width / 2 = 0.7 m) each tread is 0.27 m deep.
name: spiral
description: 12-step spiral staircase turning left, 22 deg and 0.15 m per step
scene:
  steps: 12
  rise: 0.15
  spiral_angle_deg: 22.0
  inner_radius: 0.25
  width: 0.9
  arc_segment_deg: 5.5
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}
seed: 14

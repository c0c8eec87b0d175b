# Treads with a 0.03 m protruding nosing: each tread's front edge overhangs its riser, hiding
# the back 0.03 m of the tread below from above.
name: nosing
description: 5 steps of 0.15 m rise and 0.28 m tread with a 0.03 m protruding nosing
scene:
  steps: 5
  rise: 0.15
  run: 0.28
  width: 1.0
  nosing: 0.03
  tread_thickness: 0.04
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}
seed: 5

# The paper's indoor stairs: 4 steps, 0.13 m rise, 0.28 m treads, closed risers.
name: stairs_4
description: 4 steps of 0.13 m rise and 0.28 m tread (the paper's indoor stairs)
scene:
  steps: 4
  rise: 0.13
  run: 0.28
  width: 1.0
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}   # on the floor 0.8 m before the first riser, facing it
seed: 4

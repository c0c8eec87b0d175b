# Up a flight, across a landing, down a flight back to the floor.
name: up_and_down
description: 4 steps up (0.13 x 0.28 m), a 1.0 m landing, 4 steps down to the floor
scene:
  steps: 4
  rise: 0.13
  run: 0.28
  width: 1.0
  landing_depth: 1.0
  down_steps: 4
  down_rise: 0.13
  down_run: 0.28
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}
seed: 8

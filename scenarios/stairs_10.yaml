# The paper's Gazebo trials: 10 steps of 0.10 m x 0.30 m.
name: stairs_10
description: 10 steps of 0.10 m rise and 0.30 m tread (as in the paper's Gazebo trials)
scene:
  steps: 10
  rise: 0.10
  run: 0.30
  width: 1.2
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}
seed: 10

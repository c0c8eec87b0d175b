# The paper's indoor stairs with absorptive (near-black) treads: the depth camera drops many
# returns on them (sim.depth_noise.dark_dropout_prob).
name: dark_treads
description: stairs_4 geometry with dark, absorptive treads
scene:
  steps: 4
  rise: 0.13
  run: 0.28
  width: 1.0
  tread_material: dark
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}
seed: 7
config:
  sim:
    depth_noise:
      dark_dropout_prob: 0.6

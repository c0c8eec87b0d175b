# Open risers: thin 0.04 m tread slabs with nothing under them; the camera sees through the gaps.
name: open_risers
description: 6 open-riser steps of 0.15 m rise and 0.28 m tread, 0.02 m nosing, glossy treads
scene:
  steps: 6
  rise: 0.15
  run: 0.28
  width: 0.9
  nosing: 0.02
  open_risers: true
  tread_thickness: 0.04
  tread_material: glossy
start: {x: -0.8, y: 0.0, yaw_deg: 0.0}
seed: 6

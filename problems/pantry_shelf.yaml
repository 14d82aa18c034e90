# yaml-language-server: $schema=../docs/tasp.schema.json
# pantry_shelf (issue 11): put a tin from a stand onto the bottom board of a low cubby.
# The cubby's ceiling is 17 cm above its board: a tin grasped from the top cannot go in
# (the hand stands above it), a tin grasped from the side can. The grasp is chosen at
# the Pick, which succeeds either way; only the Place finds out, blocked by fixed
# geometry, and refinement must jump back to the Pick for another grasp.
#
# Layout (metres, world frame, z up): the arm stands at the origin, straight up; the
# stand (top at 0.3) at y = 0.55; the cubby's board (top at 0.3) at x = 0.6, open
# towards the arm, its ceiling board from 0.47 to 0.49; the tin 0.06 x 0.06 x 0.12.
tasp: 1
name: pantry_shelf
description: Shelve a tin in a low cubby; only a side grasp fits under its ceiling.
manifest: ../manifests/bench/iiwa_pantry.yaml

objects:
  ground:
    shape: {box: [2.0, 2.0, 0.1], color: [0.8, 0.8, 0.75, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
  stand:
    type: surface
    shape: {box: [0.25, 0.25, 0.3], xyz: [0.0, 0.0, 0.15], color: [0.5, 0.4, 0.3, 1]}
    pose: {xyz: [0.0, 0.55, 0.0]}
    surface: {size: [0.25, 0.25], xyz: [0.0, 0.0, 0.3], margin: 0.03}
  cubby:
    type: surface
    pose: {xyz: [0.6, 0.0, 0.0]}
    shapes:
      - {box: [0.25, 0.4, 0.3], xyz: [0.0, 0.0, 0.15], color: [0.6, 0.5, 0.35, 1]}
      - {box: [0.25, 0.4, 0.02], xyz: [0.0, 0.0, 0.48], color: [0.6, 0.5, 0.35, 1]}
      - {box: [0.02, 0.4, 0.19], xyz: [0.115, 0.0, 0.395], color: [0.55, 0.45, 0.3, 1]}
    surface: {size: [0.25, 0.4], xyz: [0.0, 0.0, 0.3], margin: 0.04}
  tin:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.06, 0.06, 0.12], color: [0.8, 0.7, 0.2, 1]}
    pose: {xyz: [0.0, 0.55, 0.36]}

robot:
  configuration: zero

allowed_contacts:
  - [stand, ground]
  - [cubby, ground]

init:
  - hand_empty()
derive: ['on']

goal:
  - on(tin, cubby)

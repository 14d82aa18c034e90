# yaml-language-server: $schema=../../docs/tasp.schema.json
# Drop a can from a crate into a deep tub: the tub's walls stand 12 cm above its floor,
# 16 cm apart, so a can held from the side cannot go in (the hand beside it meets a
# wall), a can held from the top can. The manifest names the two grasp families, so
# the choice is the task planner's; its first plan takes the can from the side (the
# Pick refines), the Place fails for every side grasp, and refinement learns
# "Place(can, tub) is infeasible while held_with(can, side)"; the next plan takes the
# can from the top (docs/refinement.md, failure facts).
tasp: 1
name: deep_tub
description: Put a can into a deep tub; only a top grasp fits between its walls.
manifest: iiwa_grasp_families.yaml

objects:
  cellar_floor:
    shape: {box: [2.0, 2.0, 0.1], color: [0.7, 0.7, 0.65, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
  crate:
    type: surface
    shape: {box: [0.24, 0.24, 0.3], xyz: [0.0, 0.0, 0.15], color: [0.45, 0.35, 0.25, 1]}
    pose: {xyz: [0.0, -0.55, 0.0]}
    surface: {size: [0.24, 0.24], xyz: [0.0, 0.0, 0.3], margin: 0.03}
  tub:
    type: surface
    pose: {xyz: [0.55, 0.1, 0.0]}
    shapes:
      - {box: [0.2, 0.2, 0.3], xyz: [0.0, 0.0, 0.15], color: [0.3, 0.4, 0.6, 1]}
      - {box: [0.2, 0.02, 0.12], xyz: [0.0, 0.09, 0.36], color: [0.3, 0.4, 0.6, 1]}
      - {box: [0.2, 0.02, 0.12], xyz: [0.0, -0.09, 0.36], color: [0.3, 0.4, 0.6, 1]}
      - {box: [0.02, 0.16, 0.12], xyz: [0.09, 0.0, 0.36], color: [0.3, 0.4, 0.6, 1]}
      - {box: [0.02, 0.16, 0.12], xyz: [-0.09, 0.0, 0.36], color: [0.3, 0.4, 0.6, 1]}
    surface: {size: [0.16, 0.16], xyz: [0.0, 0.0, 0.3], margin: 0.045}
  can:
    type: item
    movable: true
    mass: 0.3
    shape: {box: [0.058, 0.058, 0.115], color: [0.7, 0.1, 0.1, 1]}
    pose: {xyz: [0.0, -0.55, 0.3575]}

robot:
  configuration: zero

allowed_contacts:
  - [crate, cellar_floor]
  - [tub, cellar_floor]

init:
  - hand_empty()
derive: ['on']

goal:
  - on(can, tub)

# yaml-language-server: $schema=../docs/tasp.schema.json
# crate_loading (issue 11): a fixed iiwa loads two tins (cocoa, tea) into a narrow crate
# and moves a milk carton onto a ledge. The crate holds the two tins only side by side
# at its two ends: a first tin set down near the crate's middle would leave no room for
# the second. Placements packed on a lattice of the tin's footprint put them there at
# once; problems/mixed_crate.yaml (a jar and a tin of different sizes) is where a
# back-jump is still needed.
#
# Layout (metres, world frame, z up): the arm stands at the origin; the ground's top is
# at z = 0; the crate (0.12 x 0.15, 4 cm high) at x = 0.55; the tins 0.06 x 0.06 x 0.12
# at y = +-0.45; the carton at (-0.1, 0.5); the ledge (10 cm high) behind the arm.
tasp: 1
name: crate_loading
description: Load two tins into a narrow crate and put the milk on the ledge.
manifest: ../manifests/bench/kuka_cook.yaml

objects:
  ground:
    type: region
    shape: {box: [2.0, 2.0, 0.1], color: [0.8, 0.8, 0.75, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
    surface: {size: [2.0, 2.0], xyz: [0.0, 0.0, 0.05], margin: 0.05}
  crate:
    type: region
    shape: {box: [0.12, 0.15, 0.04], color: [0.55, 0.4, 0.25, 1]}
    pose: {xyz: [0.55, 0.0, 0.02]}
    surface: {size: [0.12, 0.15], xyz: [0.0, 0.0, 0.02], margin: 0.005}
  ledge:
    type: region
    shape: {box: [0.3, 0.3, 0.1], color: [0.5, 0.5, 0.6, 1]}
    pose: {xyz: [-0.5, 0.0, 0.05]}
    surface: {size: [0.3, 0.3], xyz: [0.0, 0.0, 0.05], margin: 0.03}
  cocoa:
    type: food
    movable: true
    mass: 0.2
    shape: {box: [0.06, 0.06, 0.12], color: [0.8, 0.7, 0.2, 1]}
    pose: {xyz: [0.15, 0.45, 0.06]}
  tea:
    type: food
    movable: true
    mass: 0.2
    shape: {box: [0.06, 0.06, 0.12], color: [0.2, 0.6, 0.8, 1]}
    pose: {xyz: [0.15, -0.45, 0.06]}
  milk:
    type: food
    movable: true
    mass: 0.3
    shape: {box: [0.06, 0.075, 0.16], color: [0.7, 0.3, 0.3, 1]}
    pose: {xyz: [-0.1, 0.5, 0.08]}

robot:
  configuration: zero

allowed_contacts:
  - [crate, ground]
  - [ledge, ground]

init:
  - hand_empty()
derive: ['on']

goal:
  - on(cocoa, crate)
  - on(tea, crate)
  - on(milk, ledge)

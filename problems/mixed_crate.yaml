# yaml-language-server: $schema=../docs/tasp.schema.json
# mixed_crate: a fixed iiwa loads a small spice jar (4 x 4 cm) and a tin (6 x 6 cm) into
# a narrow crate (12 x 17 cm) and moves a milk carton onto a ledge. Placements are
# packed on a lattice of each object's own footprint, nearest the arm first, which puts
# the jar at the crate's middle: the tin then has no room left, several steps later
# (the carton is moved in between). Refinement must jump back to the jar's placement,
# take another (an end of the crate), and refine every step after it again from the
# world that changed. Objects of different sizes are where a lattice alone cannot
# pack: the back-jump is what finds the arrangement.
#
# Layout (metres, world frame, z up): the arm stands at the origin; the ground's top is
# at z = 0; the crate (0.12 x 0.17, 4 cm high) at x = 0.55; the jar and the tin at
# y = +-0.45; the carton at (-0.1, 0.5); the ledge (10 cm high) behind the arm.
tasp: 1
name: mixed_crate
description: Load a spice jar and a tin into a narrow crate and put the milk on the ledge.
manifest: ../manifests/bench/kuka_cook.yaml

objects:
  ground:
    type: region
    shape: {box: [2.0, 2.0, 0.1], color: [0.8, 0.8, 0.75, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
    surface: {size: [2.0, 2.0], xyz: [0.0, 0.0, 0.05], margin: 0.05}
  crate:
    type: region
    shape: {box: [0.12, 0.17, 0.04], color: [0.55, 0.4, 0.25, 1]}
    pose: {xyz: [0.55, 0.0, 0.02]}
    surface: {size: [0.12, 0.17], xyz: [0.0, 0.0, 0.02], margin: 0.005}
  ledge:
    type: region
    shape: {box: [0.3, 0.3, 0.1], color: [0.5, 0.5, 0.6, 1]}
    pose: {xyz: [-0.5, 0.0, 0.05]}
    surface: {size: [0.3, 0.3], xyz: [0.0, 0.0, 0.05], margin: 0.03}
  spice:
    type: food
    movable: true
    mass: 0.1
    shape: {box: [0.04, 0.04, 0.1], color: [0.8, 0.7, 0.2, 1]}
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
  - on(spice, crate)
  - on(tea, crate)
  - on(milk, ledge)

# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed iiwa moves one block from the floor onto a tray: the smallest whole pipeline
# (2 steps, ~2 s), for tests of the command line.
tasp: 1
name: move_block
description: Move the block from the floor onto the tray.
manifest: ../../manifests/bench/kuka_cook.yaml
objects:
  floor:
    type: region
    shape: {box: [2.0, 2.0, 0.1], color: [0.85, 0.85, 0.8, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
    surface: {size: [2.0, 2.0], xyz: [0.0, 0.0, 0.05], margin: 0.05}
  tray:
    type: region
    shape: {box: [0.25, 0.25, 0.05], color: [0.3, 0.4, 0.9, 1]}
    pose: {xyz: [-0.5, 0.0, 0.025]}
    surface: {size: [0.25, 0.25], xyz: [0.0, 0.0, 0.025], margin: 0.03}
  block:
    type: food
    movable: true
    mass: 0.1
    shape: {box: [0.06, 0.075, 0.2], color: [0.2, 0.8, 0.2, 1]}
    pose: {xyz: [0.0, 0.5, 0.1]}
robot:
  configuration: zero
allowed_contacts:
  - [block, floor]
init:
  - hand_empty()
derive: ['on']
goal:
  - on(block, tray)

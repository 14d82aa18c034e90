# yaml-language-server: $schema=tasp.schema.json
# Move the block b1 from the floor onto the tray (written by `tasp init`). Try:
#   tasp validate problem.yaml
#   tasp plan problem.yaml -o out
#   tasp simulate out
# Layout (metres, world frame, z up): the arm stands at the origin; the floor's top is
# at z = 0; the block stands 0.5 m to the arm's left (+y), the tray 0.5 m behind (-x).
tasp: 1
name: move_block
description: Move the block from the floor onto the tray.
manifest: manifest.yaml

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
  b1:
    type: block
    movable: true
    mass: 0.1
    shape: {box: [0.06, 0.075, 0.2], color: [0.2, 0.8, 0.2, 1]}
    pose: {xyz: [0.0, 0.5, 0.1]}

robot:
  configuration: zero

allowed_contacts:
  - [b1, floor]               # it stands on the floor

init:
  - hand_empty()
derive: ['on']                # on(b1, floor) and the like, from the poses

goal:
  - on(b1, tray)

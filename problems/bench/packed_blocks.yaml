# yaml-language-server: $schema=../../docs/tasp.schema.json
# packed_blocks (issue 7): put five blocks from a table onto a small plate at its centre.
# The plate is crowded at the end (five 7 cm blocks on a 27 cm plate), so every placement
# must leave room for the next ones: refinement samples placements around the blocks
# already placed and jumps back to an earlier placement when the plate is full.
#
# Layout (metres, world frame, z up): the table (0.6 x 1.2, 0.73 high) is centred at the
# origin, its long side along y; the plate lies on the table's centre. The robot starts
# at (-1, 0) facing +x. The arm reaches about 0.95 m from the base, so no place reaches
# the whole table: from p_west (in front of the west side) it reaches the west blocks and
# the plate up to x = 0.05, from p_east the east blocks and the plate down to x = -0.05.
# Blocks (0.07 x 0.07 x 0.1) stand on both halves, at least 0.05 m apart and from the
# plate; each place's `near` list names the blocks it reaches.
tasp: 1
name: packed_blocks
description: Pack five blocks onto a plate at the centre of a table.
manifest: ../../manifests/bench/blocks.yaml

objects:
  floor: {shape: {box: [4.0, 4.0, 0.1], color: [0.85, 0.85, 0.8, 1]},
          pose: {xyz: [0.0, 0.0, -0.05]}}
  table:
    type: support
    pose: {xyz: [0.0, 0.0, 0.0]}
    shape: {box: [0.6, 1.2, 0.73], xyz: [0.0, 0.0, 0.365], color: [0.6, 0.45, 0.3, 1]}
    surface: {size: [0.6, 1.2], xyz: [0.0, 0.0, 0.73], margin: 0.02}
  plate:
    type: support
    pose: {xyz: [0.0, 0.0, 0.73]}
    shape: {box: [0.27, 0.27, 0.01], xyz: [0.0, 0.0, 0.005], color: [0.9, 0.9, 0.95, 1]}
    surface: {size: [0.27, 0.27], xyz: [0.0, 0.0, 0.01], margin: 0.005}
  b1:
    type: block
    movable: true
    mass: 0.2
    shape: {box: [0.07, 0.07, 0.1], xyz: [0.0, 0.0, 0.05], color: [0.8, 0.2, 0.2, 1]}
    pose: {xyz: [-0.22, -0.3, 0.73]}
  b2:
    type: block
    movable: true
    mass: 0.2
    shape: {box: [0.07, 0.07, 0.1], xyz: [0.0, 0.0, 0.05], color: [0.8, 0.2, 0.2, 1]}
    pose: {xyz: [0.22, -0.15, 0.73]}
  b3:
    type: block
    movable: true
    mass: 0.2
    shape: {box: [0.07, 0.07, 0.1], xyz: [0.0, 0.0, 0.05], color: [0.8, 0.2, 0.2, 1]}
    pose: {xyz: [-0.22, 0.0, 0.73]}
  b4:
    type: block
    movable: true
    mass: 0.2
    shape: {box: [0.07, 0.07, 0.1], xyz: [0.0, 0.0, 0.05], color: [0.8, 0.2, 0.2, 1]}
    pose: {xyz: [0.22, 0.15, 0.73]}
  b5:
    type: block
    movable: true
    mass: 0.2
    shape: {box: [0.07, 0.07, 0.1], xyz: [0.0, 0.0, 0.05], color: [0.8, 0.2, 0.2, 1]}
    pose: {xyz: [-0.22, 0.3, 0.73]}
places:
  p_start: {base: [-1.0, 0.0, 0.0]}
  p_west: {base: [-0.92, 0.0, 0.0], near: [b1, b3, b5, plate]}
  p_east: {base: [0.92, 0.0, 3.1416], near: [b2, b4, plate]}

robot:
  base: [-1.0, 0.0, 0.0]
  place: p_start
  configuration: stow

allowed_contacts:
  - [plate, table]

init:
  - robot_at(p_start)
  - hand_empty()
derive: ['on', near]

goal:
  - on(b1, plate)
  - on(b2, plate)
  - on(b3, plate)
  - on(b4, plate)
  - on(b5, plate)

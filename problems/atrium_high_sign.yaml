# yaml-language-server: $schema=../docs/tasp.schema.json
# atrium_high_sign (issue 11): Spot must wipe a sign mounted 3 m up a wall, with a
# sponge from a side table. The task plan exists (fetch the sponge, walk to the sign,
# wipe it), but the sign's centre is far beyond the arm's reach from any base pose
# in front of it: refinement must say so (exit 4 with the reach, the distance and the
# nearest reachable point), quickly, and not retry the same plan with the same budget.
#
# Layout (metres, world frame, z up): one room, 6 x 4; the sign on the north wall
# (y = 1.95), its centre 3.0 m above the floor; the side table in the south-west corner.
tasp: 1
name: atrium_high_sign
description: Wipe a sign mounted 3 m high, out of reach (exit 4 with the reach).
manifest: ../manifests/spot.yaml

objects:
  ground: {shape: {box: [6.2, 4.2, 0.1], color: [0.85, 0.85, 0.8, 1]},
           pose: {xyz: [0.0, 0.0, -0.05]}}
  north_wall: {shape: {box: [6.2, 0.1, 3.6]}, pose: {xyz: [0.0, 2.05, 1.8]}}
  sign:
    type: board
    pose: {xyz: [0.5, 1.99, 3.0], rpy: [0.0, 0.0, -1.5708]}   # surface centre, +x into the room
    shape: {box: [0.02, 0.8, 0.6], xyz: [-0.01, 0.0, 0.0], color: [0.95, 0.95, 0.95, 1]}
  side_table:
    type: support
    pose: {xyz: [-2.2, -1.4, 0.0]}
    shape: {box: [0.6, 0.5, 0.7], xyz: [0.0, 0.0, 0.35], color: [0.5, 0.4, 0.3, 1]}
    surface: {size: [0.6, 0.5], xyz: [0.0, 0.0, 0.7], margin: 0.03}
  sponge:
    type: movable
    movable: true
    mass: 0.1
    shape: {box: [0.12, 0.05, 0.04], color: [0.9, 0.8, 0.2, 1]}
    pose: {xyz: [-2.2, -1.4, 0.72]}
    frames:
      face: {xyz: [0.0, 0.0, -0.02], rpy: [0.0, 1.5708, 0.0]}

places:
  dock: {base: [1.5, -1.0, 3.1416]}
  at_table: {base: [-1.3, -1.4, 3.1416], near: [side_table]}
  at_sign: {base: [0.5, 1.1, 1.5708], near: [sign]}

robot:
  base: [1.5, -1.0, 3.1416]
  place: dock
  configuration: stow

allowed_contacts:
  - [sponge, side_table]

init:
  - robot_at(dock)
  - hand_empty()
  - dirty(sign)
  - accessible(side_table)
  - near(at_table, side_table)
  - near(at_sign, sign)
derive: ['on']

goal:
  - not dirty(sign)

# yaml-language-server: $schema=../../docs/tasp.schema.json
# A prize in a cubby at the back of a ledge, taken only from the front. A guard block
# stands on the strip of the ledge right in front of it, and the goal wants the guard back on that
# strip when the prize is on the stand. Lifting the guard and setting it straight
# back (the shortest plan once "while guard is unmoved, Pick(prize) is blocked" is
# known) puts it in the way again, wherever on the strip it lands: refinement learns
# that the guard blocks the pick while it rests on the ledge, and the plan that parks
# it on the stand, moves the prize and brings the guard back is the one that
# refines (docs/refinement.md, movable obstructers).
tasp: 1
name: return_the_guard
description: Move the prize behind the guard to the stand; the guard ends where it was.
manifest: spot_pick_place.yaml

objects:
  ground: {shape: {box: [4.0, 4.0, 0.1], color: [0.85, 0.85, 0.8, 1]}, pose: {xyz: [0.0, 0.0, -0.05]}}
  ledge:
    type: table
    pose: {xyz: [0.87, 0.0, 0.0]}
    shape: {box: [0.5, 0.4, 0.3], xyz: [0.0, 0.0, 0.15], color: [0.55, 0.4, 0.3, 1]}
    # only the strip in front of the nook receives objects: the guard's place
    surface: {size: [0.07, 0.12], xyz: [0.075, 0.0, 0.3], margin: 0.0}
  nook_top: {shape: {box: [0.14, 0.26, 0.01], color: [0.45, 0.3, 0.2, 1]}, pose: {xyz: [1.065, 0.0, 0.45]}}
  nook_left: {shape: {box: [0.14, 0.02, 0.145]}, pose: {xyz: [1.065, 0.12, 0.3725]}}
  nook_right: {shape: {box: [0.14, 0.02, 0.145]}, pose: {xyz: [1.065, -0.12, 0.3725]}}
  stand:
    type: table
    pose: {xyz: [0.72, -0.31, 0.0]}
    shape: {box: [0.24, 0.17, 0.3], xyz: [0.0, 0.0, 0.15], color: [0.5, 0.5, 0.55, 1]}
    surface: {size: [0.22, 0.15], xyz: [0.0, 0.0, 0.3], margin: 0.01}
  prize:
    type: movable
    movable: true
    mass: 0.1
    shape: {box: [0.04, 0.04, 0.12], color: [0.9, 0.7, 0.1, 1]}
    pose: {xyz: [0.13, 0.0, 0.36], relative_to: ledge}
  guard:
    type: movable
    movable: true
    mass: 0.1
    shape: {box: [0.04, 0.04, 0.12], color: [0.3, 0.3, 0.8, 1]}
    pose: {xyz: [0.945, 0.0, 0.36]}

robot:
  base: [0.0, 0.0, 0.0]
  configuration: stow

allowed_contacts:
  - [prize, ledge]
  - [guard, ledge]

init:
  - hand_empty()
derive: ['on']

goal:
  - on(prize, stand)
  - on(guard, ledge)

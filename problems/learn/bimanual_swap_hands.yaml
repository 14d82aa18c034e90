# yaml-language-server: $schema=../../docs/tasp.schema.json
# Two arms, honey on a cracker: the cracker lies far out on the right-hand side, the
# spreader near the middle. Whichever hand takes the spreader must also spread, and the
# left arm cannot reach the cracker with it, so the only plan that refines holds the
# pot in the LEFT hand and spreads with the right one. Nothing in the problem says so:
# refinement learns that the spread is infeasible for the left hand in the context it
# failed in, and the task planner swaps the hands (docs/refinement.md, failure facts).
tasp: 1
name: bimanual_swap_hands
description: Hold the pot, open it, take the spreader, scoop, spread on the far-right cracker.
manifest: ../../manifests/bimanual.yaml

objects:
  ground: {shape: {box: [3.0, 3.0, 0.1]}, pose: {xyz: [0.0, 0.0, -0.05]}}
  bench:
    pose: {xyz: [0.7, 0.0, 0.0]}
    shapes:
      - {box: [0.7, 1.4, 0.05], xyz: [0.0, 0.0, 0.725], color: [0.5, 0.5, 0.55, 1]}
      - {box: [0.6, 1.3, 0.7], xyz: [0.0, 0.0, 0.35], color: [0.4, 0.4, 0.45, 1]}
    surface: {size: [0.6, 1.3], xyz: [0.0, 0.0, 0.75], margin: 0.03, slots: 2}
  honey_pot:
    type: jar
    movable: true
    mass: 0.4
    pose: {xyz: [0.6, 0.02, 0.75]}
    state: closed
    models:
      closed:
        shapes:
          - {cylinder: {radius: 0.035, length: 0.12}, xyz: [0.0, 0.0, 0.06],
             color: [0.9, 0.7, 0.2, 1]}
          - {cylinder: {radius: 0.038, length: 0.03}, xyz: [0.0, 0.0, 0.135],
             color: [0.2, 0.2, 0.8, 1]}
        frames:
          lid: {xyz: [0.0, 0.0, 0.15]}
          mouth: {xyz: [0.0, 0.0, 0.12]}
          grasp: {xyz: [0.0, 0.0, 0.07], rpy: [0.0, -1.5708, 0.0]}
      open:
        shapes:
          - {cylinder: {radius: 0.035, length: 0.12}, xyz: [0.0, 0.0, 0.06],
             color: [0.9, 0.7, 0.2, 1]}
        frames:
          mouth: {xyz: [0.0, 0.0, 0.12]}
          grasp: {xyz: [0.0, 0.0, 0.07], rpy: [0.0, -1.5708, 0.0]}
    parts:
      lid:
        shapes: [{cylinder: {radius: 0.038, length: 0.03}, color: [0.2, 0.2, 0.8, 1]}]
  spreader:
    type: knife
    movable: true
    mass: 0.05
    pose: {xyz: [0.62, -0.22, 0.765]}
    shapes:
      - {box: [0.1, 0.025, 0.03], xyz: [-0.05, 0.0, 0.0], color: [0.1, 0.1, 0.1, 1]}
      - {box: [0.1, 0.02, 0.004], xyz: [0.05, 0.0, -0.013], color: [0.8, 0.8, 0.85, 1]}
    frames:
      blade: {xyz: [0.09, 0.0, -0.013]}
      grasp: {xyz: [-0.05, 0.0, 0.012]}
  cracker:
    type: food
    movable: true
    mass: 0.02
    pose: {xyz: [0.5, -0.56, 0.76]}
    shape: {box: [0.08, 0.08, 0.02], color: [0.85, 0.7, 0.45, 1]}

robot:
  configuration: home

allowed_contacts:
  - [honey_pot, bench]
  - [spreader, bench]
  - [cracker, bench]

init:
  - free(left)
  - free(right)
  - lid_on(honey_pot)

goal:
  - buttered(cracker)

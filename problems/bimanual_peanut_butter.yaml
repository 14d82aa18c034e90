# yaml-language-server: $schema=../docs/tasp.schema.json
# Spread peanut butter on bread with two arms (the TASP paper's second scenario).
# The jar stands in the middle of the table, the knife on the far right, the bread on
# the left. The right arm holds the jar (the task planner's choice), so the free left
# arm must reach across it for the knife: its straight joint-space path to the knife
# passes through the arm that holds the jar.
tasp: 1
name: bimanual_peanut_butter
description: Grasp the jar, open it, grasp the knife, scoop, spread.
manifest: ../manifests/bimanual.yaml

objects:
  floor: {shape: {box: [3.0, 3.0, 0.1]}, pose: {xyz: [0.0, 0.0, -0.05]}}
  table:
    pose: {xyz: [0.7, 0.0, 0.0]}
    shapes:
      - {box: [0.7, 1.2, 0.05], xyz: [0.0, 0.0, 0.725], color: [0.7, 0.55, 0.4, 1]}
      - {box: [0.6, 1.1, 0.7], xyz: [0.0, 0.0, 0.35], color: [0.6, 0.45, 0.3, 1]}
    surface: {size: [0.6, 1.1], xyz: [0.0, 0.0, 0.75], margin: 0.03, slots: 2}
  j0:
    type: jar
    movable: true
    mass: 0.4
    pose: {xyz: [0.6, 0.0, 0.75]}               # bottom centre, on the table
    state: closed
    models:
      closed:
        shapes:
          - {cylinder: {radius: 0.035, length: 0.12}, xyz: [0.0, 0.0, 0.06],
             color: [0.8, 0.6, 0.3, 1]}
          - {cylinder: {radius: 0.038, length: 0.03}, xyz: [0.0, 0.0, 0.135],
             color: [0.9, 0.1, 0.1, 1]}
        frames:
          lid: {xyz: [0.0, 0.0, 0.15]}
          mouth: {xyz: [0.0, 0.0, 0.12]}
          grasp: {xyz: [0.0, 0.0, 0.07], rpy: [0.0, -1.5708, 0.0]}   # from the side
      open:
        shapes:
          - {cylinder: {radius: 0.035, length: 0.12}, xyz: [0.0, 0.0, 0.06],
             color: [0.8, 0.6, 0.3, 1]}
        frames:
          mouth: {xyz: [0.0, 0.0, 0.12]}
          grasp: {xyz: [0.0, 0.0, 0.07], rpy: [0.0, -1.5708, 0.0]}   # from the side
    parts:
      lid:
        shapes: [{cylinder: {radius: 0.038, length: 0.03}, color: [0.9, 0.1, 0.1, 1]}]
  k0:
    type: knife
    movable: true
    mass: 0.05
    pose: {xyz: [0.62, -0.33, 0.765]}
    shapes:
      - {box: [0.1, 0.025, 0.03], xyz: [-0.05, 0.0, 0.0], color: [0.1, 0.1, 0.1, 1]}
      - {box: [0.1, 0.02, 0.004], xyz: [0.05, 0.0, -0.013], color: [0.8, 0.8, 0.85, 1]}
    frames:
      blade: {xyz: [0.09, 0.0, -0.013]}
      grasp: {xyz: [-0.05, 0.0, 0.012]}
  b0:
    type: food
    movable: true
    mass: 0.03
    pose: {xyz: [0.6, 0.35, 0.76]}
    shape: {box: [0.1, 0.1, 0.02], color: [0.9, 0.8, 0.55, 1]}

robot:
  configuration: home

allowed_contacts:
  - [j0, table]
  - [k0, table]
  - [b0, table]

init:
  - free(left)
  - free(right)
  - lid_on(j0)

goal:
  - buttered(b0)

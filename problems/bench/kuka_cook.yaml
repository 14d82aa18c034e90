# yaml-language-server: $schema=../../docs/tasp.schema.json
# The classic pick / clean / cook TAMP benchmark (issue 7): a fixed KUKA iiwa at the
# origin, straight up; wash the celery in the sink, cook it on the stove, and bring the
# arm back to the all-zero configuration. The radish is an obstacle only.
# Layout (metres, world frame, z up): the floor's top is at z = 0; the sink at x = -0.5,
# the stove at x = +0.5, the celery at y = +0.5, the radish at y = -0.5.
tasp: 1
name: kuka_cook
description: Clean the celery in the sink, cook it on the stove, return home.
manifest: ../../manifests/bench/kuka_cook.yaml

objects:
  floor:
    type: region
    shape: {box: [2.0, 2.0, 0.1], color: [0.85, 0.85, 0.8, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
    surface: {size: [2.0, 2.0], xyz: [0.0, 0.0, 0.05], margin: 0.05}
  sink:
    type: basin
    shape: {box: [0.25, 0.25, 0.05], color: [0.3, 0.4, 0.9, 1]}
    pose: {xyz: [-0.5, 0.0, 0.025]}
    surface: {size: [0.25, 0.25], xyz: [0.0, 0.0, 0.025], margin: 0.03}
  stove:
    type: hob
    shape: {box: [0.25, 0.25, 0.05], color: [0.9, 0.3, 0.2, 1]}
    pose: {xyz: [0.5, 0.0, 0.025]}
    surface: {size: [0.25, 0.25], xyz: [0.0, 0.0, 0.025], margin: 0.03}
  celery:
    type: food
    movable: true
    mass: 0.1
    shape: {box: [0.06, 0.075, 0.2], color: [0.2, 0.8, 0.2, 1]}
    pose: {xyz: [0.0, 0.5, 0.1]}
  radish:                                   # an obstacle only: no type, never moved
    shape: {box: [0.06, 0.06, 0.2], color: [0.8, 0.2, 0.5, 1]}
    pose: {xyz: [0.0, -0.5, 0.1]}

robot:
  configuration: zero

allowed_contacts:
  - [celery, floor]

init:
  - hand_empty()
derive: ['on']

goal:
  - cooked(celery)
goal_configuration: {arm: zero}

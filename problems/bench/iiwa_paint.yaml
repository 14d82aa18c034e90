# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed iiwa paints a tile (manifests/bench/iiwa_paint.yaml): the brush lies on the
# bench to the arm's right, the paint pot stands in front, the tile lies to the left.
# The brush is seen hanging bristles-down after the dip and is laid flat for the
# stroke, so an in-hand estimate off in the world plane at that look is off along the
# bristles' normal on the tile (the class of the bimanual Spread, issue 16).
# Layout (metres, world frame, z up): the floor's top at z = 0, the arm's axis at the
# origin, the bench's top at z = 0.3.
tasp: 1
name: iiwa_paint
description: Grasp the brush, dip it in the pot, paint the tile.
manifest: ../../manifests/bench/iiwa_paint.yaml

objects:
  floor: {shape: {box: [2.0, 2.0, 0.1]}, pose: {xyz: [0.0, 0.0, -0.05]}}
  bench:
    pose: {xyz: [0.6, 0.0, 0.0]}
    shapes:
      - {box: [0.4, 0.9, 0.04], xyz: [0.0, 0.0, 0.28], color: [0.5, 0.5, 0.55, 1]}
      - {box: [0.36, 0.86, 0.26], xyz: [0.0, 0.0, 0.13], color: [0.4, 0.4, 0.45, 1]}
    surface: {size: [0.4, 0.9], xyz: [0.0, 0.0, 0.3], margin: 0.03}
  b1:
    type: brush
    movable: true
    mass: 0.05
    pose: {xyz: [0.55, -0.3, 0.315], rpy: [0.0, 0.0, 1.5708]}
    shapes:
      - {box: [0.1, 0.022, 0.03], xyz: [-0.05, 0.0, 0.0], color: [0.55, 0.3, 0.1, 1]}
      - {box: [0.08, 0.03, 0.006], xyz: [0.04, 0.0, -0.012], color: [0.9, 0.9, 0.8, 1]}
    frames:
      bristles: {xyz: [0.075, 0.0, -0.012]}
      grasp: {xyz: [-0.05, 0.0, 0.012]}
  p1:
    type: pot
    movable: true
    mass: 0.5
    pose: {xyz: [0.55, 0.0, 0.3]}
    shape: {cylinder: {radius: 0.04, length: 0.09}, xyz: [0.0, 0.0, 0.045],
            color: [0.2, 0.3, 0.8, 1]}
    frames:
      mouth: {xyz: [0.0, 0.0, 0.09]}
  t1:
    type: tile
    movable: true
    mass: 0.2
    pose: {xyz: [0.5, 0.3, 0.305]}
    shape: {box: [0.12, 0.12, 0.01], color: [0.85, 0.8, 0.75, 1]}

robot:
  configuration: ready

allowed_contacts:
  - [b1, bench]
  - [p1, bench]
  - [t1, bench]

init:
  - hand_empty()

goal:
  - painted(t1)

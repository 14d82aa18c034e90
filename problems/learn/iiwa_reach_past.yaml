# yaml-language-server: $schema=../../docs/tasp.schema.json
# Take a flask from under a canopy past a row of jars: the canopy rules out a grasp from
# the top and its posts and back wall every side but the robot's, so the hand must come
# in level along the row. Nothing says the jars are in the way. The first plan picks the
# flask at once; the failed queries touch only the jars nearest the flask, and with
# those out the arm still meets the farther ones on its way in, so blame widens to the
# movables the step could still meet (docs/refinement.md) and learns one fact per jar;
# the next plan shelves the jars on the side table first.
tasp: 1
name: iiwa_reach_past
description: Pick a flask from under a canopy, past a row of jars in front of it.
manifest: iiwa_grasp_families.yaml

objects:
  lab_floor:
    shape: {box: [2.0, 2.0, 0.1], color: [0.75, 0.75, 0.7, 1]}
    pose: {xyz: [0.0, 0.0, -0.05]}
  bench:
    type: surface
    shape: {box: [0.5, 0.3, 0.25], xyz: [0.0, 0.0, 0.125], color: [0.55, 0.5, 0.45, 1]}
    pose: {xyz: [0.55, 0.0, 0.0]}
    surface: {size: [0.46, 0.26], xyz: [0.0, 0.0, 0.25], margin: 0.01}
  canopy:
    shape: {box: [0.1, 0.22, 0.01], color: [0.4, 0.4, 0.45, 1]}
    pose: {xyz: [0.745, 0.0, 0.415]}
  post_left:
    shape: {box: [0.1, 0.01, 0.16]}
    pose: {xyz: [0.745, 0.105, 0.33]}
  post_right:
    shape: {box: [0.1, 0.01, 0.16]}
    pose: {xyz: [0.745, -0.105, 0.33]}
  back_wall:
    shape: {box: [0.01, 0.22, 0.16]}
    pose: {xyz: [0.79, 0.0, 0.33]}
  side_table:
    type: surface
    shape: {box: [0.4, 0.3, 0.25], xyz: [0.0, 0.0, 0.125], color: [0.5, 0.5, 0.55, 1]}
    pose: {xyz: [0.1, 0.55, 0.0]}
    surface: {size: [0.36, 0.26], xyz: [0.0, 0.0, 0.25], margin: 0.01}
  flask:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.05, 0.05, 0.12], color: [0.2, 0.7, 0.3, 1]}
    pose: {xyz: [0.72, 0.0, 0.31]}
  jar1:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.04, 0.04, 0.1], color: [0.8, 0.6, 0.2, 1]}
    pose: {xyz: [0.63, 0.0, 0.30]}
  jar2:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.04, 0.04, 0.1], color: [0.8, 0.6, 0.2, 1]}
    pose: {xyz: [0.57, 0.0, 0.30]}
  jar3:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.04, 0.04, 0.1], color: [0.8, 0.6, 0.2, 1]}
    pose: {xyz: [0.51, 0.0, 0.30]}
  jar4:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.04, 0.04, 0.1], color: [0.8, 0.6, 0.2, 1]}
    pose: {xyz: [0.45, 0.0, 0.30]}
  jar5:
    type: item
    movable: true
    mass: 0.2
    shape: {box: [0.04, 0.04, 0.1], color: [0.8, 0.6, 0.2, 1]}
    pose: {xyz: [0.39, 0.0, 0.30]}

robot:
  configuration: zero

allowed_contacts:
  - [bench, lab_floor]
  - [side_table, lab_floor]
  - [canopy, post_left]
  - [canopy, post_right]
  - [canopy, back_wall]
  - [post_left, back_wall]
  - [post_right, back_wall]
  - [post_left, bench]
  - [post_right, bench]
  - [back_wall, bench]

init:
  - hand_empty()
derive: ['on']

goal:
  - holding(flask)

# Defect: a $param in a problem fact
tasp: 1
name: broken
manifest: ../fixtures/mini.yaml
objects:
  table: {type: support, shape: {box: [1.0, 0.6, 0.7]}, pose: {xyz: [1.0, 0.0, 0.35]}}
  cup:
    type: movable
    movable: true
    mass: 0.2
    shape: {sphere: 0.04}
    pose: {xyz: [1.0, 0.0, 0.74]}
    frames: {face: {xyz: [0.0, 0.0, -0.04]}}
  b1: {type: board, shape: {box: [0.02, 0.8, 0.6]}, pose: {xyz: [2.0, -1.0, 1.0]}}
robot: {base: [0.0, 0.0, 0.0]}
init: [hand_empty(), dirty($b)]
goal: [not dirty(b1)]

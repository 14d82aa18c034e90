# Defect: a pose on a frame that one static model of its object lacks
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
    pose: {relative_to: d1, frame: handle}
    frames: {face: {xyz: [0.0, 0.0, -0.04]}}
  d1:
    type: door
    state: closed
    models:
      closed: {shapes: [{box: [0.04, 0.9, 2.0]}], frames: {handle: {xyz: [-0.05, 0.7, 1.0]}}}
      open: {shapes: [{box: [0.9, 0.04, 2.0]}], frames: {knob: {xyz: [0.7, 0.05, 1.0]}}}
  b1: {type: board, shape: {box: [0.02, 0.8, 0.6]}, pose: {xyz: [2.0, -1.0, 1.0]}}
rooms:
  hall: {x: [-3.0, 0.0], y: [-2.0, 2.0]}
  lab: {x: [0.0, 3.0], y: [-2.0, 2.0]}
places:
  p_hall: {room: hall, base: [-1.0, 0.0, 0.0]}
  p_lab: {room: lab, base: [1.0, -0.6, 0.0]}
passages:
  - {between: [hall, lab], door: d1, when: open}
robot: {base: [-1.0, 0.0, 0.0], place: p_hall}
init: [robot_at(p_hall), hand_empty(), dirty(b1)]
goal: [not dirty(b1)]

# A room with a door whose closed state is its joint's lower limit (the Spot door's is
# the upper one): tests/world/test_end_stops.py.
tasp: 1
name: swing_door
manifest: ../../manifest/fixtures/mini.yaml
objects:
  table: {type: support, shape: {box: [1.0, 0.6, 0.7]}, pose: {xyz: [1.0, 0.0, 0.35]}}
  cup:
    type: movable
    movable: true
    mass: 0.2
    shape: {sphere: 0.04}
    pose: {xyz: [1.0, 0.0, 0.74]}
    frames: {face: {xyz: [0.0, 0.0, -0.04]}}
  d2:
    type: door
    pose: {xyz: [0.0, -0.35, 0.0]}
    state: closed
    models:
      closed: {shapes: [{box: [0.03, 0.7, 2.0], xyz: [0.0, 0.35, 1.0]}],
               frames: {handle: {xyz: [-0.05, 0.6, 1.0]}}}
      open: {shapes: [{box: [0.7, 0.03, 2.0], xyz: [-0.35, 0.0, 1.0]}],
             frames: {handle: {xyz: [-0.6, -0.05, 1.0]}}}
    sim_model: {urdf: swing_door.urdf, joint: hinge, states: {closed: 0.0, open: 1.5}}
  b1: {type: board, shape: {box: [0.02, 0.8, 0.6]}, pose: {xyz: [2.0, -1.0, 1.0]}}
rooms:
  hall: {x: [-3.0, 0.0], y: [-2.0, 2.0]}
  lab: {x: [0.0, 3.0], y: [-2.0, 2.0]}
places:
  p_hall: {room: hall, base: [-1.0, 0.0, 0.0]}
  p_lab: {room: lab, base: [1.0, -0.6, 0.0]}
passages:
  - {between: [hall, lab], door: d2, when: open}
robot: {base: [-1.0, 0.0, 0.0], place: p_hall}
init: [robot_at(p_hall), hand_empty(), dirty(b1)]
goal: [not dirty(b1)]

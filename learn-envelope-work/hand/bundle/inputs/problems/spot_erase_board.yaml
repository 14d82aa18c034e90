# yaml-language-server: $schema=../docs/tasp.schema.json
# The TASP paper's mobile-manipulation task: erase the board in room B with the eraser
# that lies in a closed drawer in room A. The door d1 swings into room B; when open it
# occupies the floor in front of the board. Nothing here says so: the planner finds out.
#
# Layout (metres, world frame, z up): room A x in [-4, 0], room B x in [0, 4],
# y in [-1.4, 3] for both. The dividing wall at x = 0 has a 0.9 m doorway, y in
# [-0.45, 0.45], hinged at (0, -0.45). Board b1 hangs on room B's south wall.
tasp: 1
name: spot_erase_board
description: Erase the board; the open door blocks it, so the plan is non-monotonic.
manifest: ../manifests/spot.yaml

objects:
  floor: {shape: {box: [8.4, 4.8, 0.1], color: [0.85, 0.85, 0.8, 1]},
          pose: {xyz: [0.0, 0.8, -0.05]}}
  wall_north: {shape: {box: [8.2, 0.1, 2.0]}, pose: {xyz: [0.0, 3.05, 1.0]}}
  wall_south: {shape: {box: [8.2, 0.1, 2.0]}, pose: {xyz: [0.0, -1.45, 1.0]}}
  wall_west: {shape: {box: [0.1, 4.6, 2.0]}, pose: {xyz: [-4.05, 0.8, 1.0]}}
  wall_east: {shape: {box: [0.1, 4.6, 2.0]}, pose: {xyz: [4.05, 0.8, 1.0]}}
  wall_mid_south: {shape: {box: [0.1, 1.05, 2.0]}, pose: {xyz: [0.0, -0.975, 1.0]}}
  wall_mid_north: {shape: {box: [0.1, 2.6, 2.0]}, pose: {xyz: [0.0, 1.75, 1.0]}}

  d1:
    type: door
    pose: {xyz: [0.0, -0.45, 0.0]}          # the hinge, on the wall's centre line
    state: closed
    models:
      closed:
        shapes: [{box: [0.04, 0.9, 2.0], xyz: [0.0, 0.45, 1.0], color: [0.55, 0.35, 0.2, 1]}]
        frames:
          handle: {xyz: [-0.06, 0.75, 0.9]}                   # room A side, tip faces +x
      open:
        shapes: [{box: [0.9, 0.04, 2.0], xyz: [0.45, 0.0, 1.0], color: [0.55, 0.35, 0.2, 1]}]
        frames:
          handle: {xyz: [0.8, 0.06, 0.9], rpy: [0.0, 0.0, 0.0]}  # room B side, north face
    sim_model:
      urdf: ../robots/door.urdf
      joint: hinge
      states: {closed: 0.0, open: -1.5708}

  c1:
    type: chest
    pose: {xyz: [-3.2, 0.0, 0.0]}           # front face centre, drawer pulls out along +x
    state: closed
    models:
      closed:
        shapes: [{box: [0.5, 0.8, 0.8], xyz: [-0.25, 0.0, 0.4], color: [0.6, 0.45, 0.3, 1]}]
        frames:
          drawer: {xyz: [-0.25, 0.0, 0.57]}
          handle: {xyz: [0.04, 0.0, 0.65]}
      open:
        shapes:
          - {box: [0.5, 0.8, 0.55], xyz: [-0.25, 0.0, 0.275], color: [0.6, 0.45, 0.3, 1]}
          - {box: [0.5, 0.8, 0.05], xyz: [-0.25, 0.0, 0.775], color: [0.6, 0.45, 0.3, 1]}
          - {box: [0.45, 0.7, 0.02], xyz: [0.1, 0.0, 0.56]}          # drawer bottom
          - {box: [0.02, 0.78, 0.2], xyz: [0.335, 0.0, 0.65]}        # drawer front
          - {box: [0.45, 0.02, 0.15], xyz: [0.1, 0.35, 0.64]}        # drawer sides
          - {box: [0.45, 0.02, 0.15], xyz: [0.1, -0.35, 0.64]}
        frames:
          drawer: {xyz: [0.1, 0.0, 0.57]}
          handle: {xyz: [0.39, 0.0, 0.65]}
    surface: {size: [0.3, 0.5], xyz: [0.1, 0.0, 0.57], margin: 0.03}

  e1:
    type: movable
    movable: true
    mass: 0.1
    shape: {box: [0.12, 0.05, 0.04], color: [0.2, 0.3, 0.8, 1]}
    pose: {relative_to: c1, frame: drawer, xyz: [0.0, 0.0, 0.02]}
    frames:
      face: {xyz: [0.0, 0.0, -0.02], rpy: [0.0, 1.5708, 0.0]}    # the felt, +x out of it

  f1:
    type: cabinet
    pose: {xyz: [2.5, 2.7, 0.0]}
    shape: {box: [0.8, 0.5, 0.6], xyz: [0.0, 0.0, 0.3], color: [0.5, 0.5, 0.55, 1]}
    surface: {size: [0.6, 0.3], xyz: [0.0, 0.0, 0.6], margin: 0.03, slots: 1}

  b1:
    type: board
    pose: {xyz: [0.8, -1.38, 1.0], rpy: [0.0, 0.0, 1.5708]}   # surface centre, +x into room B
    shape: {box: [0.02, 0.8, 0.6], xyz: [-0.01, 0.0, 0.0], color: [0.95, 0.95, 0.95, 1]}

rooms:
  room_a: {x: [-4.0, 0.0], y: [-1.4, 3.0]}
  room_b: {x: [0.0, 4.0], y: [-1.4, 3.0]}

places:
  p_start: {room: room_a, base: [-1.5, 2.0, 0.0]}
  p_c1: {room: room_a, base: [-2.2, 0.0, 3.1416], near: [c1]}
  p_d1_a: {room: room_a, base: [-1.0, 0.0, 0.0], near: [d1]}
  p_d1_b: {room: room_b, base: [1.45, 0.25, 3.1416], near: [d1]}
  p_f1: {room: room_b, base: [2.5, 1.85, 1.5708], near: [f1]}
  p_b1: {room: room_b, base: [0.8, -0.53, -1.5708], near: [b1]}

passages:
  - {between: [room_a, room_b], door: d1, when: open}

robot:
  base: [-1.5, 2.0, 0.0]
  place: p_start
  configuration: stow

allowed_contacts:
  - [e1, c1]          # the eraser rests in the drawer

init:
  - robot_at(p_start)
  - hand_empty()
  - dirty(b1)
  - accessible(f1)
  - near(p_c1, c1)
  - near(p_d1_a, d1)
  - near(p_d1_b, d1)
  - near(p_f1, f1)
  - near(p_b1, b1)
derive: ['on']

goal:
  - not dirty(b1)

# yaml-language-server: $schema=../docs/tasp.schema.json
# Spot with arm: the mobile manipulator of the TASP paper (its first scenario).
# Seven black-box skills of five implementation classes. Envelope frames:
#   board b1: origin on the writing surface, +x out of the board into the room;
#   door: origin at the hinge, frames per static model; chest: origin at its front.
tasp: 1
name: spot
description: Spot with a 6-DoF arm, seven heterogeneous skills.
robot:
  name: spot
  urdf: ../robots/spot_arm.urdf
  base:
    kind: planar
    joints: [base_x, base_y, base_yaw]
    footprint: {box: [1.1, 0.5], padding: 0.05}
  groups:
    arm:
      joints: [arm_sh0, arm_sh1, arm_el0, arm_el1, arm_wr0, arm_wr1]
      tip: gripper_tip
      gripper: {joints: [arm_f1x], open: [-1.0], closed: [0.0]}
  configurations:
    stow: {arm: [0.0, -3.1, 3.1, 0.0, 0.0, 0.0]}
  padding: 0.01

types:
  location: object
  support: object        # something objects rest on or in
  chest: support
  cabinet: support
  movable: object
  door: object
  board: object

predicates:
  robot_at: [location]
  near: [location, object]
  hand_empty: []
  holding: [movable]
  'on':
    args: [movable, support]
    kind: derived
    relation: 'on'
    description: the object rests on or in the support (derived from the poses)
  accessible:
    args: [support]
    description: the support is open for picking and placing
  dirty:
    args: [board]
    kind: classifier
    classifier: tasp_cli.skills.classifiers:board_dirty
    description: decided at execution time from the erased coverage

skills:
  GoTo:
    description: Navigate the base to a place (grid A* over the footprint).
    params: {to: location}
    navigate: {to: $to, at: robot_at}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:navigate

  Pick:
    description: Grasp a movable object from a support, motion planned.
    params: {obj: movable, src: support, at: location}
    pre:
      - hand_empty()
      - robot_at($at)
      - near($at, $src)
      - on($obj, $src)
      - accessible($src)
    effects:
      - holding($obj)
      - not hand_empty()
      - not on($obj, $src)
    grasps:
      object: $obj
      poses:
        # from the top: tip +x down, jaws closing across the 5 cm width; the object rests
        # on the fixed lower jaw, 2 cm below the tip
        - {xyz: [0.0, -0.005, 0.01], rpy: [0.0, 1.5708, 1.5708]}
      symmetry: {axis: z, count: 2}
      approach: {direction: [1.0, 0.0, 0.0], distance: 0.1}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      changes: [{attach: $obj, group: arm}]
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.15}, then: stow}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Place:
    description: Put the held object down at a placement sampled on a support.
    params: {obj: movable, dst: support, at: location}
    pre:
      - holding($obj)
      - robot_at($at)
      - near($at, $dst)
      - accessible($dst)
    effects:
      - not holding($obj)
      - hand_empty()
      - on($obj, $dst)
    envelope:
      changes: [{detach: $obj, onto: $dst}]
    head: {approach: {direction: [1.0, 0.0, 0.0], distance: 0.08}}
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.15}, then: stow}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:place

  OpenDrawer:
    description: Pull the chest's drawer open by playing back a handle-relative trajectory.
    params: {chest: chest, at: location}
    pre:
      - hand_empty()
      - robot_at($at)
      - near($at, $chest)
    effects: [accessible($chest)]
    envelope:
      initiation:
        tip: {relative_to: $chest, frame: handle, rpy: [0.0, 0.0, 3.1416],
              tol: {xyz: 0.01, rpy: 0.1}}
      termination:
        tip: {relative_to: initiation, xyz: [-0.35, 0.0, 0.0], tol: {xyz: 0.02, rpy: 0.1}}
      sweep: [{relative_to: $chest, box: [0.4, 0.8, 0.25], xyz: [0.2, 0.0, 0.65]}]
      changes: [{model: $chest, from: closed, to: open}]
    head: {approach: {direction: [1.0, 0.0, 0.0], distance: 0.1}}
    # the pull ends with the hand close to the body: let go upwards
    tail: {retreat: {direction: [0.0, 0.0, 1.0], distance: 0.08}, then: stow}
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, 0.0, 0.0], [-0.1, 0.0, 0.0], [-0.2, 0.0, 0.0], [-0.35, 0.0, 0.0]],
               frame: initiation}

  OpenDoor:
    description: The vendor's built-in door-opening routine (push the door open).
    params: {door: door, at: location}
    pre:
      - hand_empty()
      - robot_at($at)
      - near($at, $door)
    envelope:
      initiation:
        tip: {relative_to: $door, frame: handle, rpy: [0.0, 0.0, 0.0],
              tol: {xyz: 0.02, rpy: 0.15}}
      sweep: [{relative_to: $door, box: [0.89, 0.89, 1.9], xyz: [0.505, 0.475, 1.0]}]
      changes: [{model: $door, from: closed, to: open}]
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.1}, then: stow}
    implementation:
      class: builtin
      sim: tasp_cli.skills.builtin:open_door

  CloseDoor:
    description: A behaviour-cloned policy that pushes an open door shut.
    params: {door: door, at: location}
    pre:
      - hand_empty()
      - robot_at($at)
      - near($at, $door)
    envelope:
      initiation:
        tip: {relative_to: $door, frame: handle, rpy: [0.0, 0.0, -1.5708],
              tol: {xyz: 0.03, rpy: 0.2}}
      sweep: [{relative_to: $door, box: [0.89, 0.89, 1.9], xyz: [0.505, 0.475, 1.0]}]
      changes: [{model: $door, from: open, to: closed}]
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.1}, then: stow}
    implementation:
      class: learned_policy
      sim: tasp_cli.skills.learned_policy:close_door
      params: {weights: close_door.npz, max_steps: 400}

  Erase:
    description: Wipe the board with the held eraser under force control.
    params: {board: board, eraser: movable, at: location}
    pre:
      - holding($eraser)
      - dirty($board)
      - robot_at($at)
      - near($at, $board)
    effects: [not dirty($board)]
    envelope:
      initiation:
        base:
          relative_to: $board
          x: [0.75, 0.95]
          y: [-0.15, 0.15]
          yaw: {face: $board, tol: 0.2}
        tip:
          relative_to: $board
          tool: {object: $eraser, frame: face}
          xyz: [0.0, 0.2, 0.0]
          rpy: [0.0, 0.0, 3.1416]
          tol: {xyz: 0.01, rpy: 0.05}
      termination:
        tip: {relative_to: initiation, xyz: [0.0, 0.4, 0.0], tol: {xyz: 0.02, rpy: 0.1}}
      sweep: [{relative_to: $board, box: [0.12, 0.7, 0.45], xyz: [0.06, 0.0, 0.0]}]
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.15}, then: stow}
    implementation:
      class: force_control
      sim: tasp_cli.skills.force_control:wipe
      params: {normal_force: 15.0, force_band: [8.0, 25.0], rows: 4, coverage: 0.9}

# yaml-language-server: $schema=../../docs/tasp.schema.json
# The shipped Spot robot standing still, with a pick that grasps from the top or from the
# front and a place onto tables: the manifest of the problems in problems/learn/.
tasp: 1
name: spot_pick_place
description: Spot with a 6-DoF arm; top and front grasps, no navigation.
robot:
  name: spot
  urdf: ../../robots/spot_arm.urdf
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
  support: object
  table: support         # where cleared objects go
  movable: object

predicates:
  hand_empty: []
  holding: [movable]
  'on':
    args: [movable, support]
    kind: derived
    relation: 'on'
    description: the object rests on the support (derived from the poses)

skills:
  Pick:
    description: Grasp a block from the top (tip down) or from the front (tip level).
    params: {obj: movable, src: support}
    pre:
      - hand_empty()
      - on($obj, $src)
    effects:
      - holding($obj)
      - not hand_empty()
      - not on($obj, $src)
    grasps:
      object: $obj
      poses:
        - {xyz: [0.0, 0.0, 0.05], rpy: [0.0, 1.5708, 1.5708]}    # top, 1 cm below it
        - {xyz: [0.0, 0.0, 0.01], rpy: [-1.5708, 0.0, 0.0]}      # front, jaws level
      approach: {direction: [1.0, 0.0, 0.0], distance: 0.2}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      changes: [{attach: $obj, group: arm}]
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.15}, then: stow}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Place:
    description: Put the held block down at a placement sampled on a table.
    params: {obj: movable, dst: table}
    pre: [holding($obj)]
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

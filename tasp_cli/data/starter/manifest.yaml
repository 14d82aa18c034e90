# yaml-language-server: $schema=tasp.schema.json
# A fixed KUKA iiwa with a parallel gripper that picks and places blocks (written by
# `tasp init`; the robot is robots/kuka_iiwa_gripper.urdf, primitive geometry only).
# Tip frame: +z points out of the gripper (the approach direction), the fingers close
# along tip y; at the all-zero configuration the arm points straight up.
# Every key is described in tasp.schema.json (editors with the YAML language server
# complete and check this file with it) and in docs/manifest.md of tasp's repository.
tasp: 1
name: pick_place
description: A fixed iiwa that picks and places blocks.
robot:
  name: kuka_iiwa
  urdf: robots/kuka_iiwa_gripper.urdf
  base: {kind: fixed}
  groups:
    arm:
      joints: [j1, j2, j3, j4, j5, j6, j7]
      tip: tip
      gripper: {joints: [finger_l, finger_r], open: [0.04, 0.04], closed: [0.0, 0.0]}
  configurations:
    zero: {arm: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}    # straight up
  allowed_contacts:
    - [finger_l_link, finger_r_link]      # the finger pads touch when the gripper is closed
    - [link_5, link_7]                    # the primitive wrist's links overlap
  padding: 0.005

types:
  block: object           # what the arm moves
  region: object          # something a block rests on

predicates:
  hand_empty: []
  holding: [block]
  'on':
    args: [block, region]
    kind: derived
    relation: 'on'
    description: the block rests on the region (derived from the poses)

skills:
  Pick:
    description: Grasp a block from the top, motion planned.
    params: {obj: block, src: region}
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
        # from the top: tip +z down, the fingers closing across the object's x (6 cm),
        # the tip 3 cm below the top face
        - {xyz: [0.0, 0.0, 0.07], rpy: [3.1416, 0.0, 1.5708]}
      symmetry: {axis: z, count: 2}          # two yaws 180 degrees apart
      approach: {direction: [0.0, 0.0, 1.0], distance: 0.1}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      changes: [{attach: $obj, group: arm}]
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.1}}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Place:
    description: Put the held block down at a placement sampled on a region.
    params: {obj: block, dst: region}
    pre:
      - holding($obj)
    effects:
      - not holding($obj)
      - hand_empty()
      - on($obj, $dst)
    envelope:
      changes: [{detach: $obj, onto: $dst}]
    head: {approach: {direction: [0.0, 0.0, 1.0], distance: 0.1}}
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.1}}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:place

# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed KUKA iiwa with a parallel gripper for the classic pick / clean / cook TAMP
# benchmark (problems/bench/kuka_cook.yaml). The arm is pybullet_data's kuka_iiwa with a
# primitive gripper (robots/kuka_iiwa_gripper.urdf, see robots/README.md).
# Tip frame: +z points out of the gripper (the approach direction), the fingers close
# along tip y; at the all-zero configuration the arm points straight up.
tasp: 1
name: kuka_cook
description: A fixed iiwa that picks, places, cleans and cooks food.
robot:
  name: kuka_iiwa
  urdf: ../../robots/kuka_iiwa_gripper.urdf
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
    - [link_5, link_7]                    # the primitive wrist (see robots/README.md)
  padding: 0.005

types:
  food: object
  region: object          # something food rests on
  basin: region          # a sink
  hob: region            # a stove

predicates:
  hand_empty: []
  holding: [food]
  'on':
    args: [food, region]
    kind: derived
    relation: 'on'
    description: the food rests on the region (derived from the poses)
  cleaned:
    args: [food]
    kind: classifier
    classifier: tasp_cli.skills.classifiers:treated_clean
    description: decided at execution time (washed while it rested on a sink)
  cooked:
    args: [food]
    kind: classifier
    classifier: tasp_cli.skills.classifiers:treated_cook
    description: decided at execution time (heated while it rested on a stove)

skills:
  Pick:
    description: Grasp food from the top, motion planned.
    params: {obj: food, src: region}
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
    description: Put the held food down at a placement sampled on a region.
    params: {obj: food, dst: region}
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

  Clean:
    description: Wash the food where it rests on the sink (the sink routine, the arm
      does not move).
    params: {obj: food, sink: basin}
    pre:
      - on($obj, $sink)
    effects:
      - cleaned($obj)
    implementation:
      class: builtin
      sim: tasp_cli.skills.builtin:treat
      params: {object: obj, station: sink, mark: clean}

  Cook:
    description: Heat the clean food where it rests on the stove (the stove routine,
      the arm does not move).
    params: {obj: food, stove: hob}
    pre:
      - on($obj, $stove)
      - cleaned($obj)
    effects:
      - cooked($obj)
    implementation:
      class: builtin
      sim: tasp_cli.skills.builtin:treat
      params: {object: obj, station: stove, mark: cook}

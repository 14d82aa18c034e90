# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed iiwa that picks items from the top or the side and puts them on surfaces,
# with the grasp family a task-level choice (family: top / side): the task planner
# picks the family, refinement samples only its grasps, and a failure fact can name
# it (docs/refinement.md, failure facts).
tasp: 1
name: iiwa_grasp_families
description: A fixed iiwa that picks items from the top or the side and shelves them.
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
    - [finger_l_link, finger_r_link]
    - [link_5, link_7]
  padding: 0.005

types:
  item: object
  surface: object

predicates:
  hand_empty: []
  holding: [item]
  'on':
    args: [item, surface]
    kind: derived
    relation: 'on'
    description: the item rests on the surface (derived from the poses)

skills:
  Pick:
    description: Grasp an item from the top or from the side, motion planned.
    params: {obj: item, src: surface}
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
        # from the top: tip +z down, the tip 3 cm below the top face (item frames are
        # at their centre, items 12 cm tall)
        - {xyz: [0.0, 0.0, 0.03], rpy: [3.1416, 0.0, 1.5708], family: top}
        # from the side: tip +z along the item's +x, 2 cm above its centre (the wrist
        # clears what the item stands on), fingers across y
        - {xyz: [0.0, 0.0, 0.02], rpy: [0.0, 1.5708, 0.0], family: side}
      symmetry: {axis: z, count: 4}          # each from four sides: eight grasps
      approach: {direction: [0.0, 0.0, 1.0], distance: 0.08}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      changes: [{attach: $obj, group: arm}]
    # the retreat slants back up (the reverse of the approach's slant), so an item held
    # from the side is lifted off what it stood on, not dragged over it
    tail: {retreat: {direction: [-0.35, 0.0, -0.94], distance: 0.08}}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Place:
    description: Put the held item down at a placement sampled on a surface.
    params: {obj: item, dst: surface}
    pre:
      - holding($obj)
    effects:
      - not holding($obj)
      - hand_empty()
      - on($obj, $dst)
    envelope:
      changes: [{detach: $obj, onto: $dst}]
    # the approach slants (in the tip frame: along +z, a third of that along +x), so a
    # hand beside the item comes in from above the surface, not dragging the item over it
    head: {approach: {direction: [0.35, 0.0, 0.94], distance: 0.08}}
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.08}}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:place

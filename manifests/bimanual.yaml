# yaml-language-server: $schema=../docs/tasp.schema.json
# Two KUKA iiwa arms on a torso: the bimanual scenario of the TASP paper.
# The hands are task-level objects (type hand), so Grasp takes the hand as a parameter.
# Tip frames: +z points out of the gripper (the approach direction), as on the iiwa flange.
tasp: 1
name: bimanual
description: Bimanual peanut-butter spreading with two iiwa arms.
robot:
  name: bimanual_iiwa
  urdf: ../robots/bimanual_iiwa.urdf
  base: {kind: fixed}
  groups:
    left:
      joints: [left_j1, left_j2, left_j3, left_j4, left_j5, left_j6, left_j7]
      tip: left_tip
      gripper: {joints: [left_finger_l, left_finger_r], open: [0.04, 0.04], closed: [0.0, 0.0]}
      type: hand
    right:
      joints: [right_j1, right_j2, right_j3, right_j4, right_j5, right_j6, right_j7]
      tip: right_tip
      gripper: {joints: [right_finger_l, right_finger_r], open: [0.04, 0.04],
                closed: [0.0, 0.0]}
      type: hand
  configurations:
    home:
      left: [0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]
      right: [0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]
  allowed_contacts:                     # the finger pads touch whenever a gripper is closed
    - [left_finger_l_link, left_finger_r_link]
    - [right_finger_l_link, right_finger_r_link]
    # the primitive wrist is conservative: link 5 and link 7 "meet" past |j6| = 1.87,
    # where the real iiwa still folds freely (to 2.09)
    - [left_link_5, left_link_7]
    - [right_link_5, right_link_7]
  padding: 0.005

types:
  hand: object
  tool: object
  knife: tool
  jar: object
  food: object

predicates:
  free:
    args: [hand]
    description: the hand holds nothing
  in_hand: [object, hand]
  lid_on: [jar]
  has_butter: [knife]
  buttered:
    args: [food]
    kind: classifier
    classifier: tasp_cli.skills.classifiers:bread_covered
    description: decided at execution time from the spread coverage

skills:
  Grasp:
    description: Grasp an object from the table with a free hand, motion planned.
    params: {obj: object, hand: hand}
    pre:
      - free($hand)
    effects:
      - in_hand($obj, $hand)
      - not free($hand)
    grasps:
      object: $obj
      group: $hand
      frame: grasp                  # each object's grasp frame: where and from where it is held
      poses:
        - {xyz: [0.0, 0.0, 0.0], rpy: [3.1416, 0.0, 0.0]}     # tip +z along the frame's -z
      symmetry: {axis: z, count: 8}
      approach: {direction: [0.0, 0.0, 1.0], distance: 0.1}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      changes: [{attach: $obj, group: $hand}]
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.1}}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Open:
    description: Unscrew the lid with the free hand while the other holds the jar
      (trajectory playback under impedance control).
    params: {jar: jar, holder: hand, opener: hand}
    pre:
      - in_hand($jar, $holder)
      - free($opener)
      - lid_on($jar)
    effects:
      - not lid_on($jar)
    envelope:
      initiation:
        tip:
          group: $opener
          relative_to: $jar
          frame: lid
          rpy: [3.1416, 0.0, 0.0]
          tol: {xyz: 0.01, rpy: 0.1}
      termination:
        tip: {group: $opener, relative_to: initiation, xyz: [0.0, 0.0, -0.08],
              tol: {xyz: 0.02, rpy: 0.2}}
      changes:
        - {model: $jar, from: closed, to: open}
        # the lid is set down at the far edge of the table, where no arm goes (released
        # parts are not in the planning world: see docs/refinement.md; relative to the
        # jar it would land wherever the holding hand has turned the jar)
        - {release: lid, of: $jar, to: {relative_to: world, xyz: [0.98, 0.0, 0.765]}}
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.08}}
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, 0.0, 0.0], [0.0, 0.0, -0.02], [0.0, 0.0, -0.08]],
               twist: 3.1416, frame: initiation, impedance: {stiffness: 300.0}}

  Scoop:
    description: Scoop peanut butter from the open jar with the knife.
    params: {knife: knife, jar: jar, hand: hand}
    pre:
      - in_hand($knife, $hand)
      - not lid_on($jar)
    effects:
      - has_butter($knife)
    envelope:
      initiation:
        tip:
          group: $hand
          relative_to: $jar
          frame: mouth
          tool: {object: $knife, frame: blade}
          rpy: [0.0, 1.5708, -1.5708]          # blade down, the hand from the left arm's side
          tol: {xyz: 0.01, rpy: 0.15}
      termination:
        # the blade's x points into the jar: it dips 6 cm, turns 2 cm and lifts 10 cm
        # clear of the mouth ('via': the planner checks the dip's room too)
        tip: {group: $hand, relative_to: initiation, xyz: [-0.1, 0.0, 0.0],
              via: [[0.06, 0.0, 0.0], [0.04, 0.0, 0.02]], tol: {xyz: 0.02, rpy: 0.2}}
      sweep: [{relative_to: $jar, box: [0.1, 0.1, 0.2], xyz: [0.0, 0.0, 0.15]}]
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, 0.0, 0.0], [0.06, 0.0, 0.0], [0.04, 0.0, 0.02], [-0.1, 0.0, 0.0]],
               frame: initiation}

  Spread:
    description: Spread the butter on the bread with the knife.
    params: {knife: knife, bread: food, hand: hand}
    pre:
      - in_hand($knife, $hand)
      - has_butter($knife)
    effects:
      - buttered($bread)
      - not has_butter($knife)
    envelope:
      initiation:
        tip:
          group: $hand
          relative_to: $bread
          tool: {object: $knife, frame: blade}
          xyz: [0.04, -0.04, 0.01]         # the blade (9 cm behind its frame) over the bread
          rpy: [0.0, 0.0, 0.0]                 # the blade flat on the bread
          tol: {xyz: 0.01, rpy: 0.3}
      termination:
        tip: {group: $hand, relative_to: initiation, xyz: [0.0, 0.08, 0.0],
              tol: {xyz: 0.02, rpy: 0.2}}
      sweep: [{relative_to: $bread, box: [0.12, 0.12, 0.05], xyz: [0.0, 0.0, 0.03]}]
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.05}}
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, -0.04, 0.01], [0.0, 0.0, 0.0], [0.0, 0.04, 0.01]],
               frame: initiation}

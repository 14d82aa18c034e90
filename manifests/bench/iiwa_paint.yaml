# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed KUKA iiwa with a parallel gripper (robots/kuka_iiwa_gripper.urdf, as in
# kuka_cook) that paints a tile: grasp a brush lying on a bench, dip it bristles-down
# in a paint pot, lay it flat on the tile and stroke across it. The paint is decided at
# execution time from what the bristles covered (problems/bench/iiwa_paint.yaml).
# Tip frame: +z points out of the gripper (the approach direction), the fingers close
# along tip y.
tasp: 1
name: iiwa_paint
description: A fixed iiwa that dips a brush and paints a tile with it.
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
    ready: {arm: [0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.0]}
  allowed_contacts:
    - [finger_l_link, finger_r_link]      # the finger pads touch when the gripper is closed
    - [link_5, link_7]                    # the primitive wrist (see robots/README.md)
  padding: 0.005

types:
  tool: object
  brush: tool
  pot: object
  tile: object

predicates:
  hand_empty: []
  in_hand: [tool]
  wet: [brush]
  painted:
    args: [tile]
    kind: classifier
    classifier: tasp_cli.skills.classifiers:bread_covered
    description: decided at execution time from the share of the tile the bristles covered

skills:
  Grasp:
    description: Grasp a tool from the bench by its handle, from the top, motion planned.
    params: {obj: tool}
    pre:
      - hand_empty()
    effects:
      - in_hand($obj)
      - not hand_empty()
    grasps:
      object: $obj
      frame: grasp                  # the tool's grasp frame
      poses:
        - {xyz: [0.0, 0.0, 0.0], rpy: [3.1416, 0.0, 0.0]}     # tip +z along the frame's -z
      symmetry: {axis: z, count: 2}
      approach: {direction: [0.0, 0.0, 1.0], distance: 0.08}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      changes: [{attach: $obj, group: arm}]
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.08}}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Dip:
    description: Dip the brush bristles-down into the pot and lift it out.
    params: {brush: brush, pot: pot}
    pre:
      - in_hand($brush)
    effects:
      - wet($brush)
    envelope:
      initiation:
        tip:
          group: arm
          relative_to: $pot
          frame: mouth
          tool: {object: $brush, frame: bristles}
          rpy: [0.0, 1.5708, 1.5708]           # bristles down, the hand held sideways
          tol: {xyz: 0.01, rpy: 0.15}
      termination:
        tip: {group: arm, relative_to: initiation, xyz: [-0.08, 0.0, 0.0],
              via: [[0.04, 0.0, 0.0]], tol: {xyz: 0.02, rpy: 0.2}}
      sweep: [{relative_to: $pot, box: [0.1, 0.1, 0.2], xyz: [0.0, 0.0, 0.12]}]
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, 0.0, 0.0], [0.04, 0.0, 0.0], [-0.08, 0.0, 0.0]],
               frame: initiation}

  Paint:
    description: Stroke the wet brush, laid flat, across the tile.
    params: {brush: brush, tile: tile}
    pre:
      - in_hand($brush)
      - wet($brush)
    effects:
      - painted($tile)
      - not wet($brush)
    envelope:
      initiation:
        tip:
          group: arm
          relative_to: $tile
          tool: {object: $brush, frame: bristles}
          xyz: [0.035, -0.05, 0.005]          # the bristles (7 cm behind their frame) on the tile
          rpy: [0.0, 0.0, 0.0]
          tol: {xyz: 0.01, rpy: 0.3}
      termination:
        tip: {group: arm, relative_to: initiation, xyz: [0.0, 0.1, 0.0],
              tol: {xyz: 0.02, rpy: 0.2}}
      sweep: [{relative_to: $tile, box: [0.14, 0.14, 0.05], xyz: [0.0, 0.0, 0.03]}]
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.05}}
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, -0.05, 0.005], [0.0, 0.0, -0.004], [0.0, 0.05, 0.005]],
               frame: initiation, coverage: 0.5}

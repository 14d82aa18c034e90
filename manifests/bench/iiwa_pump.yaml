# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed KUKA iiwa with a parallel gripper (robots/kuka_iiwa_gripper.urdf, as in
# kuka_cook and iiwa_paint) that pumps a soap dispenser standing close to its base:
# the closed hand presses the pump head 5 cm down and lets it back up (a recorded
# trajectory, played back). Pressing down near the base brings the wrist towards the
# shoulder, so the elbow (j4) folds towards its limit at the bottom of the press
# (problems/bench/iiwa_pump.yaml). Tip frame: +z points out of the gripper.
tasp: 1
name: iiwa_pump
description: A fixed iiwa that presses a dispenser's pump.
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
    ready: {arm: [0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.0]}
  allowed_contacts:
    - [finger_l_link, finger_r_link]      # the finger pads touch when the gripper is closed
    - [link_5, link_7]                    # the primitive wrist (see robots/README.md)
  padding: 0.005

types:
  dispenser: object

predicates:
  dispensed: [dispenser]

skills:
  Press:
    description: Press the pump head down with the hand and let it back up (trajectory
      playback).
    params: {d: dispenser}
    pre:
      - not dispensed($d)
    effects:
      - dispensed($d)
    envelope:
      initiation:
        tip:
          group: arm
          relative_to: $d
          frame: pump
          rpy: [3.1416, 0.0, 0.0]            # the hand pointing down onto the pump head
          tol: {xyz: 0.01, rpy: 0.1}
      termination:
        # the press: 5 cm down the tip's +z and back ('via': the planner checks the
        # bottom's reach too)
        tip: {group: arm, relative_to: initiation, xyz: [0.0, 0.0, 0.0],
              via: [[0.0, 0.0, 0.05]], tol: {xyz: 0.02, rpy: 0.2}}
      changes:
        - {model: $d, from: ready, to: pumped}
    tail: {retreat: {direction: [0.0, 0.0, -1.0], distance: 0.08}}
    implementation:
      class: trajectory_playback
      sim: tasp_cli.skills.trajectory_playback:follow
      params: {path: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.05], [0.0, 0.0, 0.0]],
               frame: initiation}

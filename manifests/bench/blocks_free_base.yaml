# yaml-language-server: $schema=../../docs/tasp.schema.json
# Spot with arm packing blocks with its base free: every Pick and Place starts from a
# base pose sampled around the object it acts on (the envelope's base region), as the
# peer's PR2 samples a base pose for every grasp and placement. The robot is that of
# manifests/spot.yaml; used by problems/bench/packed_pr2like.yaml and the
# `packed_pr2like` family (benchmarks/gen/packed.py). Places are symbols with no pose
# (one per object, `near` it): a GoTo stops where the next skill's base region says.
tasp: 1
name: spot_blocks_free_base
description: Spot with a 6-DoF arm packing blocks onto a plate.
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
  location: object
  support: object        # something blocks rest on
  block: object

predicates:
  robot_at: [location]
  near:
    args: [location, object]
    kind: derived
    relation: near
    description: the place reaches the object (its near list)
  hand_empty: []
  holding: [block]
  'on':
    args: [block, support]
    kind: derived
    relation: 'on'
    description: the block rests on the support (derived from the poses)

skills:
  GoTo:
    description: Navigate the base to a place (lattice A* over the footprint).
    params: {to: location}
    navigate: {to: $to, at: robot_at}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:navigate

  Pick:
    description: Grasp a block from the top, motion planned.
    params: {obj: block, src: support, at: location}
    pre:
      - hand_empty()
      - robot_at($at)
      - near($at, $obj)
      - on($obj, $src)
    effects:
      - holding($obj)
      - not hand_empty()
      - not on($obj, $src)
    grasps:
      object: $obj
      poses:
        # from the top: tip +x down, 2 cm below the top face (the block frame is at its
        # bottom); the jaws reach 2 cm past the tip and the hand stays
        # inside the block's footprint, so blocks standing next to it are not hit
        - {xyz: [0.0, 0.0, 0.08], rpy: [0.0, 1.5708, 1.5708]}
      symmetry: {axis: z, count: 4}
      approach: {direction: [1.0, 0.0, 0.0], distance: 0.05}
      tol: {xyz: 0.005, rpy: 0.05}
    envelope:
      initiation:
        # the arm's reach band round the object: the shoulder is 0.28 m ahead of the base
        # centre and, with the hand pointing down 5 cm above a block's grasp (the
        # pre-pose), reaches about 0.66 m further; nearer than 0.6 m the body is in the way
        base:
          relative_to: $obj
          radius: [0.6, 0.94]
          yaw: {face: $obj, tol: 0.15}
      changes: [{attach: $obj, group: arm}]
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.05}, then: stow}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:pick

  Place:
    description: Put the held block down at a placement sampled on a support.
    params: {obj: block, dst: support, at: location}
    pre:
      - holding($obj)
      - robot_at($at)
      - near($at, $dst)
    effects:
      - not holding($obj)
      - hand_empty()
      - on($obj, $dst)
    envelope:
      initiation:
        base:
          relative_to: $dst
          radius: [0.6, 0.94]
          yaw: {face: $dst, tol: 0.15}
      changes: [{detach: $obj, onto: $dst}]
    head: {approach: {direction: [1.0, 0.0, 0.0], distance: 0.05}}
    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.05}, then: stow}
    implementation:
      class: motion_planned
      sim: tasp_cli.skills.motion_planned:place

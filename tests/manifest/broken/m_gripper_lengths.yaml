# Defect: a gripper with fewer open values than joints
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm:
      joints: [shoulder, elbow]
      tip: tip
      gripper: {joints: [finger], open: [0.05, 0.05], closed: [0.0]}
types: {movable: object}
predicates:
  holding: [movable]
skills:
  Pick:
    params: {obj: movable}
    effects: [holding($obj)]
    implementation: {class: motion_planned}

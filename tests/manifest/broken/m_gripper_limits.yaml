# Defect: a gripper whose open value is beyond the joint limit
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm:
      joints: [shoulder, elbow]
      tip: tip
      gripper: {joints: [finger], open: [0.08], closed: [0.0]}
types: {movable: object}
predicates:
  holding: [movable]
skills:
  Pick:
    params: {obj: movable}
    effects: [holding($obj)]
    implementation: {class: motion_planned}

# Defect: a URDF file that does not exist
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urfd
  base: {kind: fixed}
  groups:
    arm: {joints: [shoulder, elbow], tip: tip}
types: {movable: object}
predicates:
  holding: [movable]
skills:
  Pick:
    params: {obj: movable}
    effects: [holding($obj)]
    implementation: {class: motion_planned}

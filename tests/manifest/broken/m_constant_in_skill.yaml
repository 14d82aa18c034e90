# Defect: an object name where a skill literal needs a $param
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm: {joints: [shoulder, elbow], tip: tip}
types: {movable: object}
predicates:
  holding: [movable]
skills:
  Pick:
    params: {obj: movable}
    effects: [holding(cup)]
    implementation: {class: motion_planned}

# Defect: a schema error in one skill and an unknown type in another, both reported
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
    params: {obj: table}
    effects: [holding($obj)]
    implementation: {class: motion_planned}
  Drop:
    paramz: {obj: movable}
    effects: [not holding($obj)]
    implementation: {class: motion_planned}

# Defect: a literal whose argument has the wrong type
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm: {joints: [shoulder, elbow], tip: tip}
types: {movable: object, board: object}
predicates:
  holding: [movable]
skills:
  Pick:
    params: {obj: board}
    effects: [holding($obj)]
    implementation: {class: motion_planned}

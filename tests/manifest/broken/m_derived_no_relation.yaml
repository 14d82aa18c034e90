# Defect: a derived predicate without its relation
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm: {joints: [shoulder, elbow], tip: tip}
types: {movable: object}
predicates:
  holding: {args: [movable], kind: derived}
skills:
  Pick:
    params: {obj: movable}
    effects: [holding($obj)]
    implementation: {class: motion_planned}

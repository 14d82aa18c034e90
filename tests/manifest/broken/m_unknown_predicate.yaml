# Defect: a literal naming an unknown predicate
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
    effects: [holdin($obj)]
    implementation: {class: motion_planned}

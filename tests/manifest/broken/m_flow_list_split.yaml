# Defect: a two-argument literal in a flow list, split at its comma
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
  on: [movable, object]
skills:
  Pick:
    params: {obj: movable}
    pre: [on($obj, $obj)]
    effects: [holding($obj)]
    implementation: {class: motion_planned}

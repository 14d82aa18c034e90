# Defect: 'via' on a termination that is not given the initiation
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
    effects: [holding($obj)]
    envelope:
      termination:
        tip: {relative_to: $obj, via: [[0.0, 0.0, 0.05]]}
    implementation: {class: motion_planned}

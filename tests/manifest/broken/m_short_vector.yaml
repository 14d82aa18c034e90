# Defect: a position with two values instead of three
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
      initiation:
        tip: {relative_to: $obj, xyz: [0.1, 0.2]}
    implementation: {class: motion_planned}

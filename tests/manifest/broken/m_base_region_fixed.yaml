# Defect: a base region for a robot whose base is fixed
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
        base: {relative_to: $obj, x: [-0.9, -0.6], y: [-0.2, 0.2]}
    implementation: {class: motion_planned}

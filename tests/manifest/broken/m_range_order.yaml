# Defect: a range with its bounds swapped
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: planar, joints: [base_x, base_y, base_yaw], footprint: {box: [0.6, 0.4]}}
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
        base: {relative_to: $obj, x: [-0.6, -0.9], y: [-0.2, 0.2]}
    implementation: {class: motion_planned}

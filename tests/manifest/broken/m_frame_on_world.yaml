# Defect: a tip frame relative to the world, which has no named frames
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
        tip: {relative_to: world, frame: handle}
    implementation: {class: motion_planned}

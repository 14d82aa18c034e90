# Defect: a grasp approach direction of zero length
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
    grasps:
      object: $obj
      poses: [{}]
      approach: {direction: [0.0, 0.0, 0.0]}
    implementation: {class: motion_planned}

# Defect: three independent errors, all reported in one run
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm: {joints: [shoulder, elbow], tip: tipp}
types: {movable: object}
predicates:
  holding: [movable]
skills:
  Pick:
    params: {obj: moveable}
    effects: [holdin($obj)]
    implementation: {class: motion_planned}

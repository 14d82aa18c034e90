# Defect: a navigation skill whose 'at' predicate takes two arguments
tasp: 1
robot:
  name: mini
  urdf: ../fixtures/mini.urdf
  base: {kind: fixed}
  groups:
    arm: {joints: [shoulder, elbow], tip: tip}
types: {movable: object, location: object}
predicates:
  holding: [movable]
  robot_at: [location, location]
skills:
  Pick:
    params: {obj: movable}
    effects: [holding($obj)]
    implementation: {class: motion_planned}
  GoTo:
    params: {to: location}
    navigate: {to: $to, at: robot_at}
    implementation: {class: motion_planned}

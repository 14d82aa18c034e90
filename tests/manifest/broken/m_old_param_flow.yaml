# Defect: PDDL's ?name inside a flow mapping (not YAML: write $name)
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
  robot_at: [movable]
skills:
  Go:
    params: {obj: movable}
    navigate: {to: ?obj, at: robot_at}
    implementation: {class: motion_planned}

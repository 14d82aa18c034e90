# Defect: a YAML tag that would construct a Python object
tasp: 1
robot:
  name: !!python/object/apply:os.system [echo]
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
    implementation: {class: motion_planned}

# yaml-language-server: $schema=../../docs/tasp.schema.json
# A fixed iiwa pumps a soap dispenser (manifests/bench/iiwa_pump.yaml) that stands on a
# stand close to its base: the pump head is 0.30 m from the arm's axis and 0.50 m up,
# so the 5 cm press folds the elbow (j4) from -1.97 to -2.07 rad, 0.02 rad from its
# limit, at the bottom, and a dispenser a few mm nearer or lower takes it past (the
# class of the bimanual Open's lift, issue 16: no other arm configuration at the same
# start helps, a start elsewhere inside the initiation envelope does).
# Layout (metres, world frame, z up): the floor's top at z = 0, the arm's axis at the
# origin, the stand's top at z = 0.35.
tasp: 1
name: iiwa_pump
description: Press the dispenser's pump.
manifest: ../../manifests/bench/iiwa_pump.yaml

objects:
  floor: {shape: {box: [2.0, 2.0, 0.1]}, pose: {xyz: [0.0, 0.0, -0.05]}}
  stand:
    pose: {xyz: [0.4, 0.0, 0.0]}
    shapes:
      - {box: [0.26, 0.4, 0.03], xyz: [0.0, 0.0, 0.335], color: [0.5, 0.5, 0.55, 1]}
      - {box: [0.22, 0.36, 0.32], xyz: [0.0, 0.0, 0.16], color: [0.4, 0.4, 0.45, 1]}
    surface: {size: [0.26, 0.4], xyz: [0.0, 0.0, 0.35], margin: 0.02}
  d1:
    type: dispenser
    movable: true
    mass: 0.6
    pose: {xyz: [0.3, 0.0, 0.35]}
    models:
      ready:
        shapes:
          - {cylinder: {radius: 0.035, length: 0.1}, xyz: [0.0, 0.0, 0.05],
             color: [0.9, 0.9, 0.95, 1]}
          - {cylinder: {radius: 0.008, length: 0.04}, xyz: [0.0, 0.0, 0.12],
             color: [0.3, 0.3, 0.3, 1]}
      pumped:
        shapes:
          - {cylinder: {radius: 0.035, length: 0.1}, xyz: [0.0, 0.0, 0.05],
             color: [0.9, 0.9, 0.95, 1]}
          - {cylinder: {radius: 0.008, length: 0.04}, xyz: [0.0, 0.0, 0.12],
             color: [0.3, 0.3, 0.3, 1]}
    state: ready
    frames:
      pump: {xyz: [0.0, 0.0, 0.15]}

robot:
  configuration: ready

allowed_contacts:
  - [d1, stand]

goal:
  - dispensed(d1)

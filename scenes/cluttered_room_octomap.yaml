# A cluttered room known only from a synthetic OctoMap (.bt, 5 cm voxels): the scan of
# maps/cluttered_room_primitives.yaml by tools/scan (amflat-scan: points on the surfaces, 5 mm
# noise, 20 holes of 15 cm), e.g.
#   build/amflat-scan scenes/maps/cluttered_room_primitives.yaml scenes/maps/cluttered_room.bt --seed 2
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
name: cluttered_room_octomap
description: >
  Multirotor (2.5 kg, 0.25 m radius) with a 2-link planar arm (0.35 m + 0.3 m) hanging down,
  crossing a scanned room (5 m x 4 m, 2.5 m high; a pillar, a crate stack, a table, a shelf)
  from (0.8, 0.8, 1.3) to (4.2, 3.2, 1.3).
robot:
  base:
    mass: 2.5
    inertia: [0.025, 0.025, 0.045]
    collision: {type: cylinder, radius: 0.25, length: 0.1}
  limits:
    thrust: [2.0, 66.0]
    tilt_max: 0.4
    base_torque: [5.0, 5.0, 1.5]
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.35, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.3
        com: [-0.175, 0, 0]
        inertia: [5.0e-5, 3.1e-3, 3.1e-3]
        radius: 0.02
        limits: {q: [-3.0, 0.3], dq: 3.0, tau: 6.0}
      - dh: {a: 0.3, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.15, 0, 0]
        inertia: [4.0e-5, 1.9e-3, 1.9e-3]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 3.0}
world:
  bounds: {min: [0.4, 0.4, 1.0], max: [4.6, 3.6, 2.0]}
  clearance: 0.05
  octomap: {file: maps/cluttered_room.bt}
task:
  start: {xyz: [0.8, 0.8, 1.3], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [4.2, 3.2, 1.3], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

# The primitive scene behind the shipped map scenes (cluttered_room_cloud.yaml,
# cluttered_room_octomap.yaml): a 5 m x 4 m room, 2.5 m high, with a pillar, a crate stack, a
# table and a shelf. Not planned itself (it lives outside scenes/'s top level): tools/scan turns
# it into the scans, e.g.
#   build/amflat-scan scenes/maps/cluttered_room_primitives.yaml scenes/maps/cluttered_room.ply --seed 1
#   build/amflat-scan scenes/maps/cluttered_room_primitives.yaml scenes/maps/cluttered_room.bt --seed 2
# Units: m, kg, s, rad, N, N m.
name: cluttered_room_primitives
description: >
  Multirotor (2.5 kg, 0.25 m radius) with a 2-link planar arm (0.35 m + 0.3 m) hanging down,
  crossing a cluttered room from (0.8, 0.8, 1.3) to (4.2, 3.2, 1.3).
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
  obstacles:
    - {type: box, size: [5.0, 4.0, 0.05], xyz: [2.5, 2.0, -0.025]}     # floor, top at z = 0
    - {type: box, size: [5.0, 0.05, 2.5], xyz: [2.5, -0.025, 1.25]}    # walls
    - {type: box, size: [5.0, 0.05, 2.5], xyz: [2.5, 4.025, 1.25]}
    - {type: box, size: [0.05, 4.0, 2.5], xyz: [-0.025, 2.0, 1.25]}
    - {type: box, size: [0.05, 4.0, 2.5], xyz: [5.025, 2.0, 1.25]}
    - {type: cylinder, radius: 0.15, length: 2.5, xyz: [2.5, 2.0, 1.25]}  # pillar
    - {type: box, size: [0.6, 0.6, 1.2], xyz: [2.0, 0.9, 0.6]}         # crate stack
    - {type: box, size: [0.5, 0.5, 0.5], xyz: [2.1, 1.0, 1.45]}
    - {type: box, size: [1.2, 0.8, 0.05], xyz: [3.6, 2.0, 0.75]}       # table top
    - {type: box, size: [0.4, 1.6, 1.8], xyz: [4.75, 1.2, 0.9]}        # shelf against the far wall
    - {type: sphere, radius: 0.3, xyz: [1.2, 2.9, 0.3]}                # a ball on the floor
task:
  start: {xyz: [0.8, 0.8, 1.3], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [4.2, 3.2, 1.3], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

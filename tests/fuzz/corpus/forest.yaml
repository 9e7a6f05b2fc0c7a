# Forest crossing: a multirotor with a 2-link arm, held slightly forward, flies 6.5 m through
# 18 tree trunks (vertical cylinders) planted in four staggered rows across its way.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.05 + 0.3 sin(0.5) = 0.1938 m,
# so the base origin must keep 0.4938 m + the trunk radius from every trunk axis: two trunks
# ~1.6 m apart (centres) leave the base origin a lane of ~0.3-0.45 m. The rows are staggered
# (each row's trunks stand in front of the next row's gaps), and the straight line y = 0
# runs into the trunk at (2.83, 0.01), so the path has to weave.
name: forest
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 2-link planar arm (0.2 m + 0.2 m) at
  q = [-0.9, 0.4] flies from (0, 0, 1.5) to (6.5, 0.4, 1.8) through 18 vertical trunks
  (radius 0.08-0.15 m, 5 m tall, z in [0, 5]) in rows at x ~ 1.5, 2.8, 4.1, 5.4, trunks
  1.6 m apart within a row, alternate rows offset by 0.8 m.
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 64.0]                  # ~2x the hover weight (31.4 N)
    tilt_max: 0.5
    base_torque: [4.0, 4.0, 2.0]
  arm:
    # Frame 0 5 cm below the base CoM, joint axes along -y_B: the arm swings in the base
    # x-z plane; q1 = -pi/2 hangs link 1 straight down, q1 = 0 points it along +x_B.
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}
  payload: {offset: [0, 0, 0]}

world:
  # The trunks are taller than the bounds: no way over the canopy; y in [-2.6, 2.6] keeps
  # the base origin inside the stand (rows 1 and 3 end in trunks at y ~ +-2.4).
  bounds: {min: [-0.5, -2.6, 0.8], max: [7.0, 2.6, 3.0]}
  clearance: 0.05
  obstacles:
    # row 1, x ~ 1.5
    - {type: cylinder, radius: 0.08, length: 5.0, xyz: [1.46, -2.46, 2.5]}
    - {type: cylinder, radius: 0.12, length: 5.0, xyz: [1.41, -0.79, 2.5]}
    - {type: cylinder, radius: 0.1, length: 5.0, xyz: [1.52, 0.87, 2.5]}
    - {type: cylinder, radius: 0.08, length: 5.0, xyz: [1.41, 2.39, 2.5]}
    # row 2, x ~ 2.8
    - {type: cylinder, radius: 0.08, length: 5.0, xyz: [2.75, -3.19, 2.5]}
    - {type: cylinder, radius: 0.1, length: 5.0, xyz: [2.87, -1.66, 2.5]}
    - {type: cylinder, radius: 0.08, length: 5.0, xyz: [2.83, 0.01, 2.5]}
    - {type: cylinder, radius: 0.1, length: 5.0, xyz: [2.82, 1.58, 2.5]}
    - {type: cylinder, radius: 0.12, length: 5.0, xyz: [2.71, 3.26, 2.5]}
    # row 3, x ~ 4.1
    - {type: cylinder, radius: 0.12, length: 5.0, xyz: [4.08, -2.39, 2.5]}
    - {type: cylinder, radius: 0.08, length: 5.0, xyz: [4.11, -0.77, 2.5]}
    - {type: cylinder, radius: 0.12, length: 5.0, xyz: [4.12, 0.82, 2.5]}
    - {type: cylinder, radius: 0.08, length: 5.0, xyz: [4.02, 2.43, 2.5]}
    # row 4, x ~ 5.4
    - {type: cylinder, radius: 0.15, length: 5.0, xyz: [5.42, -3.20, 2.5]}
    - {type: cylinder, radius: 0.15, length: 5.0, xyz: [5.46, -1.61, 2.5]}
    - {type: cylinder, radius: 0.1, length: 5.0, xyz: [5.37, -0.04, 2.5]}
    - {type: cylinder, radius: 0.12, length: 5.0, xyz: [5.44, 1.56, 2.5]}
    - {type: cylinder, radius: 0.15, length: 5.0, xyz: [5.41, 3.26, 2.5]}

task:
  payload: 0.0
  start: {xyz: [0, 0, 1.5], yaw: 0.0, q: [-0.9, 0.4]}
  goal: {xyz: [6.5, 0.4, 1.8], yaw: 0.0, q: [-0.9, 0.4]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

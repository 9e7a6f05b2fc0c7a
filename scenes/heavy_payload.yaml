# Heavy lift: the robot hooks a 1.5 kg package at the foot of a building and lifts it 3.3 m to
# a hand-over point in front of a fourth-floor window. With the package it has little thrust to
# spare, so the climb is thrust-limited: the planned thrust rides the reserved maximum.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Robot: the common 2.7 kg base and 2-link arm (0.2 m + 0.2 m, 0.25 kg each), with stronger
# joints (8 and 6 N m) for the load; the package hangs at the tip, the arm hanging straight down.
# Hover thrust: bare 3.2 kg x 9.81 = 31.39 N; with the package 4.7 kg x 9.81 = 46.11 N.
# Thrust limits [2, 54] N; the planner keeps an actuator reserve of 10 % of the range
# (--actuator-reserve 0.1): it plans within [2 + 5.2, 54 - 5.2] = [7.2, 48.8] N.
# Loaded hover = 94.5 % of the reserved maximum (85.4 % of the limit): 2.69 N to spare, a
# vertical acceleration of at most 2.69 / 4.7 = 0.57 m/s^2. In the audit, thrust_max's usage
# (1 - margin / half the range) is 1 - 7.89 / 26 = 0.70 at the loaded hover and 0.80 at the
# reserved maximum, more than any other bound uses (the obstacles are far, the arm barely
# moves), so thrust_max binds. With 2.0 kg (overload.yaml) the hover needs 51.0 N > 48.8 N.
# Required clearance: 0.05 + 0.3 sin(0.5) = 0.1938 m. The facade (x in [4.0, 4.3]) is the
# only obstacle; at the hand-over point the base rim is 0.4 m from it.
name: heavy_payload
description: >
  Multirotor (2.7 kg, 0.3 m radius, thrust up to 54 N) with a 2-link arm hanging below it.
  Start (0, 0, 1.2); via point 0 (1, 0, 1.0), hooks a 1.5 kg package; goal (3.3, 0, 4.3), in
  front of a window of the facade at x = 4.0, still carrying it.
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 54.0]                  # 1.17x the hover weight with the package (46.1 N)
    tilt_max: 0.5
    base_torque: [4.0, 4.0, 2.0]
  arm:
    # Frame 0 5 cm below the base CoM, joint axes along -y_B: q1 = -pi/2 hangs link 1 down.
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 8.0}
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 6.0}
  payload: {offset: [0, 0, 0]}           # the package hangs at the tip (origin of frame 2)

world:
  bounds: {min: [-1.0, -2.0, 0.9], max: [4.0, 2.0, 5.0]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [0.3, 6.0, 5.0], xyz: [4.15, 0.0, 2.5]}     # facade, x in [4.0, 4.3], z in [0, 5]

task:
  payload: 0.0
  start: {xyz: [0.0, 0.0, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}
  via:
    - {xyz: [1.0, 0.0, 1.0], yaw: 0.0, q: [-1.5707963, 0.0], payload: 1.5}   # hook the package
  goal: {xyz: [3.3, 0.0, 4.3], yaw: 0.0, q: [-1.5707963, 0.0]}                  # hand-over at the window

# What amflat plan concludes (amflat batch --check-expect): feasible, the thrust limit binding.
expect: {verdict: feasible, constraint: thrust_max}

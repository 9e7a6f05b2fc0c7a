# Overload: heavy_payload.yaml with a 2.0 kg package instead of 1.5 kg. The robot can still
# hover with it at its full thrust, but not within the thrust the planner allows itself: no
# trajectory, infeasible at the hover check, naming thrust_max.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Hover thrust with the package: (2.7 + 0.5 + 2.0) kg x 9.81 = 51.01 N. Thrust limits [2, 54] N
# less the 10 % actuator reserve (--actuator-reserve 0.1): [7.2, 48.8] N. 51.01 N > 48.8 N
# (2.2 N short), although 51.01 N < 54 N: with --actuator-reserve 0 the plan is feasible (the
# reserve is what the tracking feedback needs). The heaviest package within the reserve is
# 48.8 / 9.81 - 3.2 = 1.77 kg.
name: overload
description: >
  heavy_payload.yaml with a 2.0 kg package: the hover with it needs 51.0 N, above the 48.8 N
  the planner allows within the 54 N limit (10 % actuator reserve).
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 54.0]                  # 1.06x the hover weight with the package (51.0 N)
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
    - {xyz: [1.0, 0.0, 1.0], yaw: 0.0, q: [-1.5707963, 0.0], payload: 2.0}   # hook the package: too heavy
  goal: {xyz: [3.3, 0.0, 4.3], yaw: 0.0, q: [-1.5707963, 0.0]}                  # hand-over at the window

# What amflat plan concludes (amflat batch --check-expect): no trajectory, for the thrust limit.
expect: {verdict: infeasible, constraint: thrust_max}

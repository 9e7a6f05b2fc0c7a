# Too heavy for the elbow: the shelf_pickup.yaml robot, with a lighter elbow servo (1.5 N m),
# reaches level into the middle compartment of the same shelf to pick up a 0.5 kg jar. It
# cannot hold the jar there: no trajectory, infeasible at the hover check, naming tau2.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Static hover at the via point, arm level (q = [0, 0]), jar at the tip, moments about the
# (horizontal) joint axes, g = 9.81:
#   joint 2: g (0.25 kg x 0.15 m + 0.5 kg x 0.3 m) = 1.839 N m > 1.5 N m, its limit
#            (1.35 N m with the 10 % actuator reserve);
#   joint 1: g (0.3 x 0.175 + 0.25 x 0.5 + 0.5 x 0.65) = 4.930 N m < 5.4 N m (6 less the reserve);
#   base:    the same 4.930 N m about y_B (the mount is under the CoM) < 5.4 N m (6 less the
#            reserve; base_torque raised from shelf_pickup's 5 N m so that the base holds it).
# Thrust: (3.05 + 0.5) kg x 9.81 = 34.8 N, far below the 59.6 N the planner allows.
# The heaviest jar joint 2 can hold within the reserve: (1.35 / 9.81 - 0.0375) / 0.3 =
# 0.33 kg; shelf_pickup's 0.3 kg box plans (feasible).
# Required clearance: 0.04 + 0.25 sin(0.4) = 0.1374 m; shelf as in shelf_pickup.yaml.
name: infeasible_torque
description: >
  The shelf_pickup robot (2.5 kg, 0.25 m radius; arm 0.35 m + 0.3 m) with a 1.5 N m elbow
  servo. Start (0, -1.5, 1.2), arm hanging; via point 0 (1.55, 0, 1.10), arm level into the
  middle compartment, picks up a 0.5 kg jar; goal (0, 1.5, 1.2). Joint 2 cannot hold the jar
  with the arm level.
gravity: 9.81

robot:
  base:
    mass: 2.5
    inertia: [0.025, 0.025, 0.045]
    collision: {type: cylinder, radius: 0.25, length: 0.1}
  limits:
    thrust: [2.0, 66.0]                  # ~1.9x the hover weight with the jar (34.8 N)
    tilt_max: 0.4
    base_torque: [6.0, 6.0, 1.5]         # holds the level arm with the jar (4.93 N m)
  arm:
    # Frame 0 5 cm below the base CoM, joint axes along -y_B (the arm swings in the base
    # x-z plane): q1 = -pi/2 hangs link 1 straight down, q1 = 0 points it along +x_B.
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
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 1.5}   # a small servo: 1.5 N m stall
  payload: {offset: [0, 0, 0]}           # the jar is held at the tip (origin of frame 2)

world:
  # The floor (z = 0) is not an obstacle; z >= 0.9 keeps the hanging arm (0.7 m) above it.
  bounds: {min: [-0.5, -2.0, 0.9], max: [2.5, 2.0, 2.6]}
  clearance: 0.04
  obstacles:
    # Boards, 0.4 m deep (x in [2.0, 2.4]) and 1.2 m wide (y in [-0.6, 0.6]).
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 0.015]}   # bottom board, z in [0, 0.03]
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 0.7]}     # lower board, z in [0.685, 0.715]
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 1.4]}     # upper board, z in [1.385, 1.415]
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 1.985]}   # top board, z in [1.97, 2.0]
    # Side panels (y in [-0.63, -0.6] and [0.6, 0.63]) and back panel (x in [2.4, 2.42]).
    - {type: box, size: [0.4, 0.03, 2.0], xyz: [2.2, -0.615, 1.0]}
    - {type: box, size: [0.4, 0.03, 2.0], xyz: [2.2, 0.615, 1.0]}
    - {type: box, size: [0.02, 1.26, 2.0], xyz: [2.41, 0.0, 1.0]}

task:
  payload: 0.0
  start: {xyz: [0, -1.5, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}
  via:
    - {xyz: [1.55, 0.0, 1.10], yaw: 0.0, q: [0.0, 0.0], payload: 0.5}   # the jar: joint 2 needs 1.84 N m
  goal: {xyz: [0, 1.5, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect): no trajectory, for joint 2's torque.
expect: {verdict: infeasible, constraint: tau2}

# Forest crossing without an arm (k = 0): the issue's comparison with a quadrotor-only
# planner. A 1.5 kg quadrotor flies 10 m through seven trunks (vertical cylinders) and past a
# fallen log (a box) lying across part of its way.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# The base is a cylinder of radius 0.25 m: with the hover clearance the base origin must
# keep 0.3 m + the trunk radius from every trunk axis. The straight line y = 0 runs into the
# trunks at (2.5, 0.1) and (6.0, -0.15) and over the log's end, so the path has to weave.
name: forest_k0
description: >
  Quadrotor (1.5 kg, 0.25 m radius, 0.08 m tall cylinder), no arm, from (0, 0, 1.5) to
  (10, 0.5, 1.5) through seven trunks (radius 0.12-0.2 m, 5 m tall) at x = 2.5 to 8.5 and a
  log (3 m x 0.4 m x 0.4 m box) lying across y in [-2, 1] at x = 4.2, its top at 1.1 m.
gravity: 9.81

robot:
  base:
    mass: 1.5
    inertia: [0.015, 0.015, 0.028]
    collision: {type: cylinder, radius: 0.25, length: 0.08}
  limits:
    thrust: [1.0, 30.0]                  # ~2x the hover weight (14.7 N)
    tilt_max: 0.6
    base_torque: [1.5, 1.5, 0.6]

world:
  bounds: {min: [-1, -3, 0.6], max: [11, 3, 3.0]}
  clearance: 0.05
  obstacles:
    - {type: cylinder, radius: 0.15, length: 5.0, xyz: [2.5, 0.1, 2.5]}
    - {type: cylinder, radius: 0.12, length: 5.0, xyz: [3.2, -1.3, 2.5]}
    - {type: cylinder, radius: 0.18, length: 5.0, xyz: [3.6, 1.2, 2.5]}
    - {type: box, size: [0.4, 3.0, 0.4], xyz: [4.2, -0.5, 0.9]}        # the log
    - {type: cylinder, radius: 0.2, length: 5.0, xyz: [6.0, -0.15, 2.5]}
    - {type: cylinder, radius: 0.14, length: 5.0, xyz: [6.8, 1.4, 2.5]}
    - {type: cylinder, radius: 0.16, length: 5.0, xyz: [7.7, -1.1, 2.5]}
    - {type: cylinder, radius: 0.15, length: 5.0, xyz: [8.5, 0.6, 2.5]}

task:
  payload: 0.0
  start: {xyz: [0, 0, 1.5], yaw: 0.0}
  goal: {xyz: [10.0, 0.5, 1.5], yaw: 0.0}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

# Open field: a long flight (about 32 m) over a field with a single tree and a mast, the
# arm hanging at the start and goal and held forward at the via point.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.1 + 0.3 sin(0.5) = 0.2438 m
# (a larger world.clearance than indoors: outdoor wind). The straight line from the start to
# the via point runs into the tree's trunk at (7.5, 2.5); everything else is open.
name: open_field
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 2-link planar arm (0.2 m + 0.2 m) flies from
  (0, 0, 1.5) to a via point (15, 5, 3) and on to (30, 0, 2), over a 34 m x 15 m field with
  one tree (trunk radius 0.2 m, 3 m tall, at (7.5, 2.5); crown a 1.5 m sphere centred 4 m
  up) and one mast (radius 0.1 m, 8 m tall, at (24, -1)).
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
  # The ground (z = 0) is not an obstacle; z >= 1.0 keeps the hanging arm (0.45 m) above it.
  bounds: {min: [-2, -5, 1.0], max: [32, 10, 6]}
  clearance: 0.1
  obstacles:
    - {type: cylinder, radius: 0.2, length: 3.0, xyz: [7.5, 2.5, 1.5]}    # tree trunk, z in [0, 3]
    - {type: sphere, radius: 1.5, xyz: [7.5, 2.5, 4.0]}                   # tree crown
    - {type: cylinder, radius: 0.1, length: 8.0, xyz: [24, -1, 4.0]}      # mast, z in [0, 8]
    # A boulder as a triangle mesh (path relative to this file), about 2.2 m x 1.6 m x 1 m.
    - {type: mesh, file: meshes/boulder.stl, scale: [1.1, 0.8, 0.6], xyz: [20, 2, 0.36], rpy: [0, 0, 0.4]}

task:
  payload: 0.0
  start: {xyz: [0, 0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
  via:
    - {xyz: [15, 5, 3], yaw: 0.3, q: [-0.8, 0.3]}
  goal: {xyz: [30, 0, 2], yaw: -0.2, q: [-1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

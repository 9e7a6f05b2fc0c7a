# Pipe rack with a 3-joint non-planar arm: the arm hangs 0.53 m below its mount, so it has to
# fold to slip between two horizontal pipes, and at the via point it reaches sideways (+y)
# between two vertical pipes to a valve on a wall. Joint 1 turns the arm about the vertical,
# joint 2 pitches it, joint 3 bends the last link across the plane of joint 2 (alpha = +-pi/2:
# consecutive joint axes are perpendicular).
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.05 + 0.3 sin(0.5) = 0.1938 m.
# Room needed between the horizontal pipes (surfaces z = 1.1 and 2.0, 0.9 m apart):
#   above the base origin 0.05 + 0.1938 = 0.2438 m;
#   below it with the arm hanging: 0.05 + 0.08 + 0.25 + 0.2 + 0.02 + 0.1938 = 0.7938 m
#     (1.038 m in all: does not fit); with link 2 level (joint 2 axis 0.13 m below the base
#     origin): 0.13 + 0.02 + 0.1938 = 0.3438 m (0.588 m in all: fits, 0.31 m to spare).
# At the via point the arm points along +y_W (q1 = -pi/2), tip at (3.3, 0.73, 1.34): its
# surface 0.25 m from the wall face (y = 1.0); the arm passes between the vertical pipes at
# x = 3.0 and 3.6, their surfaces 0.26 m from its axis (it needs 0.02 + 0.1938 = 0.2138 m).
name: arm3_nonplanar
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 3-joint arm (link 1: d = 0.08 m, alpha = -pi/2;
  link 2: a = 0.25 m, alpha = pi/2; link 3: a = 0.2 m) hanging below the base. Two
  horizontal pipes along y at x = 2 (capsules of radius 0.15, axes at z = 0.95 and 2.15)
  leave a 0.9 m gap. Start (0.8, 0, 1.6), arm hanging; via point 0 (3.3, 0.3, 1.6), arm
  reaching along +y between two vertical pipes (x = 3.0 and 3.6, y = 0.8) towards a wall
  at y = 1.0; goal (0.8, -0.5, 1.5), arm hanging again.
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 66.0]                  # ~2x the hover weight (33.0 N)
    tilt_max: 0.5
    base_torque: [4.0, 4.0, 2.0]
  arm:
    # Frame 0 5 cm below the base CoM, flipped (roll pi): z_0 points down, so joint 1 turns
    # the arm about the vertical. With q = [0, -pi/2, 0] the arm hangs straight down; q2 = 0
    # holds link 2 level along x_B (for q1 = 0); q1 = -pi/2 turns the arm towards +y_B.
    mount: {xyz: [0, 0, -0.05], rpy: [3.14159265, 0, 0]}
    links:
      - dh: {a: 0.0, alpha: -1.5707963, d: 0.08, theta: 0.0}   # turret: 8 cm down, z_1 horizontal
        mass: 0.1
        com: [0, 0.04, 0]                # mid-link; frame 0's origin is at (0, 0.08, 0) in frame 1
        inertia: [5.5e-5, 1.0e-5, 5.5e-5]
        radius: 0.03
        limits: {q: [-3.0, 3.0], dq: 3.0, tau: 2.0}
      - dh: {a: 0.25, alpha: 1.5707963, d: 0.0, theta: 0.0}    # upper arm; z_2 perpendicular to z_1
        mass: 0.25
        com: [-0.125, 0, 0]
        inertia: [5.0e-5, 1.35e-3, 1.35e-3]
        radius: 0.02
        limits: {q: [-3.0, 0.3], dq: 3.0, tau: 4.0}
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}           # forearm
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [4.0e-5, 6.9e-4, 6.9e-4]
        radius: 0.02
        limits: {q: [-2.5, 2.5], dq: 3.0, tau: 2.0}
  payload: {offset: [0, 0, 0]}

world:
  # z in [1.2, 2.3]: the base cannot pass under the lower pipe (top z = 1.1) or over the
  # upper one (top z = 2.3).
  bounds: {min: [0.4, -0.8, 1.2], max: [3.8, 0.6, 2.3]}
  clearance: 0.05
  obstacles:
    # The pipe rack: two horizontal pipes along y (the capsules' z turned onto y).
    - {type: capsule, radius: 0.15, length: 6.0, xyz: [2.0, 0.0, 0.95], rpy: [1.5707963, 0, 0]}
    - {type: capsule, radius: 0.15, length: 6.0, xyz: [2.0, 0.0, 2.15], rpy: [1.5707963, 0, 0]}
    # Two vertical pipes in front of the valve wall, and the wall, y in [1.0, 1.1].
    - {type: capsule, radius: 0.04, length: 3.0, xyz: [3.0, 0.8, 1.5]}
    - {type: capsule, radius: 0.04, length: 3.0, xyz: [3.6, 0.8, 1.5]}
    - {type: box, size: [1.6, 0.1, 3.0], xyz: [3.4, 1.05, 1.5]}

task:
  payload: 0.0
  start: {xyz: [0.8, 0, 1.6], yaw: 0.0, q: [0.0, -1.5707963, 0.0]}
  via:
    - {xyz: [3.3, 0.3, 1.6], yaw: 0.0, q: [-1.5707963, -0.3, 0.0]}   # reach to the valve
  goal: {xyz: [0.8, -0.5, 1.5], yaw: 0.0, q: [0.0, -1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

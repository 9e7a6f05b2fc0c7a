# Pipe-rack inspection with a 6-joint arm: a camera at the arm's tip looks obliquely at a weld
# (at x = 0) on the flank of a low pipe, first from the +y side, then, after crossing between
# the low pipe and a second pipe above it, from the -y side. All six joints move: the turret
# turns the arm towards the pipe (q1 = +-pi/2), shoulder and elbow bring the forearm level
# beside the pipe, the forearm roll and the wrist pitch aim the camera down along the pipe
# towards the weld, and the flange roll turns the image upright (q6 = pi/2).
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Arm: an anthropomorphic arm with a spherical wrist (6 small servos, 0.52 kg in all), hanging
# below the base: frame 0 5 cm below the base CoM, z_0 down. DH (a, alpha, d, theta):
#   1 turret        (0,    pi/2, 0.06, 0)     q1 turns the arm about the vertical
#   2 upper arm     (0.18, 0,    0,    pi/2)  q2 = 0 hangs it, -pi/2 holds it level forward
#   3 elbow         (0,    pi/2, 0,    pi/2)  a servo at the elbow (zero-length link)
#   4 forearm       (0,   -pi/2, 0.15, 0)     q4 rolls the forearm about its own axis
#   5 wrist         (0,    pi/2, 0,    0)     q5 pitches the wrist (zero-length link)
#   6 flange+camera (0,    0,    0.06, 0)     q6 rolls the camera about its optical axis (z_6)
# q = 0 hangs the whole arm straight down, tip 0.50 m below the base origin. Joint torque
# limits: 1.5, 4, 4, 1.5, 1.5, 0.6 N m (servos of 1.5 N m and 4 N m stall torque, a 0.6 N m
# one at the flange). Hover 31.6 N (3.22 kg), thrust [2, 66] N.
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.05 + 0.3 sin(0.5) = 0.1938 m.
# Pipes along x: capsules of radius 0.1 with axes at y = 0, z = 0.94 (surface top 1.04) and
# z = 2.0 (surface bottom 1.9): a 0.86 m gap. Room needed in the gap around the base origin:
#   above it 0.05 + 0.1938 = 0.2438 m; below it with the arm hanging 0.50 + 0.02 + 0.1938 =
#   0.7138 m (0.958 m in all: does not fit); with the upper arm level (joint 2 axis 0.11 m
#   below the base origin, the elbow servo's radius 0.03) 0.11 + 0.03 + 0.1938 = 0.3338 m
#   (0.578 m: fits). The bounds keep the base in the rack: over the upper pipe it would need
#   z >= 2.1 + 0.05 + 0.1938 = 2.344 (bounds z <= 2.3), and z >= 1.1 keeps it above the low one.
# Inspection poses: base origin (+-0.3, +-0.6, 1.45), yaw 0, q = [+-pi/2, -0.5, -1.0, -0.8, 0.6,
# pi/2]: upper arm 0.5 rad forward of vertical, forearm level towards the pipe, camera
# (tip) at (+-0.276, +-0.316, 1.144), its surface 0.256 m from the pipe's (the tip's axis point
# 0.276 m), looking along (-+0.41, -+0.80, -0.45), down and along the pipe towards x = 0. Base
# bottom 0.36 m above the low pipe. Static torques there: shoulder 0.51 N m, elbow 0.22 N m.
name: arm6_pipe_inspection
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 6-joint arm (turret, shoulder, elbow, forearm
  roll, wrist pitch, flange roll; 0.18 m upper arm, 0.15 m forearm, 0.06 m flange) below the
  base. Two pipes along x (radius 0.1, axes at z = 0.94 and 2.0, y = 0). Start (0.8, 0.8, 1.6),
  arm hanging; via point 0 (0.3, 0.6, 1.45), camera aimed at the low pipe from +y; goal
  (-0.3, -0.6, 1.45), camera aimed at it from -y, after crossing between the pipes.
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 66.0]                  # ~2x the hover weight (31.6 N)
    tilt_max: 0.5
    base_torque: [4.0, 4.0, 2.0]
  arm:
    # Frame 0 5 cm below the base CoM, flipped (roll pi): z_0 points down.
    mount: {xyz: [0, 0, -0.05], rpy: [3.14159265, 0, 0]}
    links:
      - dh: {a: 0.0, alpha: 1.5707963, d: 0.06, theta: 0.0}          # turret
        mass: 0.1
        com: [0, -0.03, 0]               # mid-link: frame 0's origin is at (0, -0.06, 0) in frame 1
        inertia: [4.0e-5, 2.0e-5, 4.0e-5]
        radius: 0.03
        limits: {q: [-3.0, 3.0], dq: 3.0, tau: 1.5}
      - dh: {a: 0.18, alpha: 0.0, d: 0.0, theta: 1.5707963}          # upper arm
        mass: 0.15
        com: [-0.09, 0, 0]
        inertia: [3.0e-5, 4.2e-4, 4.2e-4]
        radius: 0.02
        limits: {q: [-1.75, 1.75], dq: 3.0, tau: 4.0}   # the upper arm stays below the base plane
      - dh: {a: 0.0, alpha: 1.5707963, d: 0.0, theta: 1.5707963}     # elbow servo
        mass: 0.08
        com: [0, 0, 0]
        inertia: [2.2e-5, 2.2e-5, 2.2e-5]
        radius: 0.03
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 4.0}
      - dh: {a: 0.0, alpha: -1.5707963, d: 0.15, theta: 0.0}         # forearm
        mass: 0.1
        com: [0, 0.075, 0]               # mid-link: frame 3's origin is at (0, 0.15, 0) in frame 4
        inertia: [2.0e-4, 2.0e-5, 2.0e-4]
        radius: 0.02
        limits: {q: [-3.0, 3.0], dq: 4.0, tau: 1.5}
      - dh: {a: 0.0, alpha: 1.5707963, d: 0.0, theta: 0.0}           # wrist servo
        mass: 0.05
        com: [0, 0, 0]
        inertia: [1.0e-5, 1.0e-5, 1.0e-5]
        radius: 0.025
        limits: {q: [-2.2, 2.2], dq: 4.0, tau: 1.5}
      - dh: {a: 0.0, alpha: 0.0, d: 0.06, theta: 0.0}                # flange and camera
        mass: 0.04
        com: [0, 0, -0.03]
        inertia: [1.6e-5, 1.6e-5, 8.0e-6]
        radius: 0.02
        limits: {q: [-3.0, 3.0], dq: 4.0, tau: 0.6}
  payload: {offset: [0, 0, 0]}           # no payload: the camera is part of link 6

world:
  # Between the pipes only (see the header).
  bounds: {min: [-1.5, -1.2, 1.1], max: [1.5, 1.2, 2.3]}
  clearance: 0.05
  obstacles:
    # The pipes along x (the capsules' z turned onto x), x in [-3.1, 3.1].
    - {type: capsule, radius: 0.1, length: 6.0, xyz: [0.0, 0.0, 0.94], rpy: [0, 1.5707963, 0]}    # the inspected pipe
    - {type: capsule, radius: 0.1, length: 6.0, xyz: [0.0, 0.0, 2.0], rpy: [0, 1.5707963, 0]}

task:
  payload: 0.0
  start: {xyz: [0.8, 0.8, 1.6], yaw: 0.0, q: [0, 0, 0, 0, 0, 0]}
  via:
    - {xyz: [0.3, 0.6, 1.45], yaw: 0.0, q: [1.5707963, -0.5, -1.0, -0.8, 0.6, 1.5707963]}    # inspect from +y
  goal: {xyz: [-0.3, -0.6, 1.45], yaw: 0.0, q: [-1.5707963, -0.5, -1.0, -0.8, 0.6, 1.5707963]}  # inspect from -y

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

# Window passage with a folded arm: a 2.7 kg multirotor with a 2-link planar arm hanging
# 0.4 m below its mount flies through a 1.6 m x 0.8 m window in a 0.2 m thick wall. The
# opening is tall enough for the base (plus clearances) but not for the hanging arm, so the
# planner has to fold the arm up to pass and unfold it again on the other side.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.05 + 0.3 sin(0.5) = 0.1938 m.
# Vertical room needed in the window (robot centred on the base origin at height z_c):
#   above z_c: base half-height 0.05 + 0.1938                                  = 0.2438 m
#   below z_c, arm hanging:  mount 0.05 + links 0.4 + radius 0.02 + 0.1938     = 0.6638 m
#   below z_c, arm folded level: mount 0.05 + radius 0.02 + 0.1938             = 0.2638 m
# so the hanging arm needs a 0.908 m tall opening, the folded one 0.508 m: the window's
# 0.8 m admits only a folded (or partly folded) arm. With the arm folded level the base
# origin can pass at z in [1.2 + 0.2638, 2.0 - 0.2438] = [1.464, 1.756]; with it hanging the
# range [1.864, 1.756] is empty (0.108 m short). Across, the base needs 0.3 + 0.1938 m on
# each side of its origin: y in [-0.306, 0.306] in the 1.6 m wide window.
name: window_fold
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 2-link planar arm (0.2 m + 0.2 m) hanging
  straight down at start (0.8, 0, 1.6) and goal (3.2, 0, 1.6). A wall at x = 2 (0.2 m
  thick, x in [1.9, 2.1]) spanning y in [-3, 3] and z in [0, 4] has one window, y in
  [-0.8, 0.8], z in [1.2, 2.0] (1.6 m wide, 0.8 m tall, centred at (2, 0, 1.6)). The base
  fits through it only with the arm folded.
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
    # Frame 0 5 cm below the base CoM, rolled by pi/2: joint axes along -y_B, the arm swings
    # in the base x-z plane. q1 = -pi/2 hangs link 1 straight down, q1 = 0 points it along +x_B.
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}    # link 1 stays below the base plane
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}
  payload: {offset: [0, 0, 0]}

world:
  # A geofence around the window: the base origin cannot get over, under or around the wall.
  bounds: {min: [0.3, -1.2, 1.1], max: [3.7, 1.2, 2.2]}
  clearance: 0.05
  obstacles:
    # The wall, x in [1.9, 2.1], built from four boxes around the window.
    - {type: box, size: [0.2, 6.0, 1.2], xyz: [2.0, 0.0, 0.6]}        # below: z in [0, 1.2]
    - {type: box, size: [0.2, 6.0, 2.0], xyz: [2.0, 0.0, 3.0]}        # above: z in [2.0, 4]
    - {type: box, size: [0.2, 2.2, 0.8], xyz: [2.0, -1.9, 1.6]}       # right: y in [-3, -0.8]
    - {type: box, size: [0.2, 2.2, 0.8], xyz: [2.0, 1.9, 1.6]}        # left:  y in [0.8, 3]

task:
  payload: 0.0
  start: {xyz: [0.8, 0, 1.6], yaw: 0.0, q: [-1.5707963, 0.0]}   # arm hanging straight down
  goal: {xyz: [3.2, 0, 1.6], yaw: 0.0, q: [-1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

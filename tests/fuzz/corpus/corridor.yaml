# Bridge inspection: a multirotor with a 2-link arm mounted on top of the base flies along
# the 2 m wide corridor between two girders under a bridge deck. It stops twice: once to
# reach up at the underside of the deck, once to reach sideways at the left girder. Two
# cross beams hang 0.7 m below the deck and a cable tray runs along the right girder.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.05 + 0.3 sin(0.5) = 0.1938 m.
# Height each arm pose needs above the base origin (mount 0.06, capsule radius 0.02):
#   arm straight up (q = [pi/2, 0]): 0.06 + 0.6 + 0.02 + 0.1938 = 0.8738 m
#   arm stowed (q = [0.15, 2.9], folded back over the base, tip 0.072 m above the mount):
#     about 0.06 + 0.075 + 0.02 + 0.1938 = 0.35 m;  the bare base: 0.05 + 0.1938 = 0.2438 m.
# Under a cross beam (bottom z = 1.7) the base origin must be below 1.7 - 0.35 = 1.35 with
# the arm stowed, below 0.826 with it straight up, which the bounds (z >= 1.0) exclude: the
# arm has to fold to pass each beam, and the start (z = 1.4) is too high to pass stowed.
name: corridor
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 2-link planar arm (0.3 m + 0.3 m) on top of the
  base, in the corridor y in [-1, 1] between two girders under a deck (underside z = 2.4),
  with cross beams at x = 2.5 and 5.5 (bottom z = 1.7) and a cable tray (0.3 m wide, 0.1 m
  deep) on the right girder at z = 1.2. Start (0.5, 0, 1.4), arm stowed; via point 0
  (4.0, 0, 1.45), arm straight up under the deck (tip 0.29 m below it); via point 1
  (6.5, 0.15, 1.6), yaw pi/2, arm level towards the left girder (tip 0.23 m from it); goal
  (7.5, 0, 1.3), arm stowed.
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
    # Frame 0 6 cm above the base CoM (1 cm above the top of the base), rolled by pi/2:
    # joint axes along -y_B, the arm swings in the base x-z plane; q1 = 0 points link 1
    # along +x_B, q1 = pi/2 straight up. Link 1 stays above the base plane.
    mount: {xyz: [0, 0, 0.06], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.3, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.15, 0, 0]
        inertia: [5.0e-5, 1.9e-3, 1.9e-3]
        radius: 0.02
        limits: {q: [0.0, 3.1], dq: 3.0, tau: 4.0}
      - dh: {a: 0.3, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.15, 0, 0]
        inertia: [5.0e-5, 1.9e-3, 1.9e-3]
        radius: 0.02
        limits: {q: [-2.95, 2.95], dq: 3.0, tau: 2.0}
  payload: {offset: [0, 0, 0]}

world:
  # The base origin stays in the corridor: the base (0.3 + 0.1938 m) fits between the
  # girders only for |y| <= 0.506 and under the deck only for z <= 2.156; z >= 1.0 keeps it
  # off the ground.
  bounds: {min: [0.0, -0.55, 1.0], max: [8.0, 0.55, 2.2]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [10.0, 4.0, 0.5], xyz: [4.0, 0.0, 2.65]}     # deck, z in [2.4, 2.9]
    - {type: box, size: [10.0, 0.4, 2.4], xyz: [4.0, 1.2, 1.2]}      # left girder, y in [1.0, 1.4]
    - {type: box, size: [10.0, 0.4, 2.4], xyz: [4.0, -1.2, 1.2]}     # right girder, y in [-1.4, -1.0]
    - {type: box, size: [0.2, 2.0, 0.7], xyz: [2.5, 0.0, 2.05]}      # cross beam, x in [2.4, 2.6], z in [1.7, 2.4]
    - {type: box, size: [0.2, 2.0, 0.7], xyz: [5.5, 0.0, 2.05]}      # cross beam, x in [5.4, 5.6], z in [1.7, 2.4]
    - {type: box, size: [10.0, 0.3, 0.1], xyz: [4.0, -0.85, 1.2]}     # cable tray, y in [-1.0, -0.7], z in [1.15, 1.25]

task:
  payload: 0.0
  start: {xyz: [0.5, 0, 1.4], yaw: 0.0, q: [0.15, 2.9]}          # arm stowed over the base
  via:
    - {xyz: [4.0, 0, 1.45], yaw: 0.0, q: [1.5707963, 0.0]}        # reach up at the deck
    - {xyz: [6.5, 0.15, 1.6], yaw: 1.5707963, q: [0.1, -0.1]}     # reach sideways at the left girder
  goal: {xyz: [7.5, 0, 1.3], yaw: 0.0, q: [0.15, 2.9]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

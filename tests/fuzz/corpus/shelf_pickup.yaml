# Shelf pick-and-place: the arm reaches into the middle compartment of a shelf to pick up a
# 0.3 kg box, pulls out, and puts the box down in the top compartment of the same shelf.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.04 + 0.25 sin(0.4) = 0.1374 m.
# Reaching in (q = [0, 0], the arm level along +x_B, 0.65 m from the mount to the tip):
#   base origin at x = 1.55: base rim at x = 1.80, 0.20 m from the shelf front (x = 2.0);
#   tip at x = 2.20, 0.20 m inside the compartment and 0.18 m (surface) from the back panel;
#   link axis at mid-height of the compartment, 0.315 m (surface) from the boards.
# Between the two compartments the upper board (z in [1.385, 1.415]) lies across the
# straight line, so the arm has to come out of the shelf before it goes up.
name: shelf_pickup
description: >
  Multirotor (2.5 kg, 0.25 m radius) with a 2-link planar arm (0.35 m + 0.3 m). A shelf
  (front face x = 2.0, depth 0.4 m, y in [-0.6, 0.6], z in [0, 2]) has boards at z = 0.7,
  1.4 and 2.0 (3 cm thick), side panels and a back panel. Start (0, -1.5, 1.2) with the arm
  hanging; via point 0 (1.55, -0.3, 1.10), arm level into the middle compartment, picks up
  0.3 kg; via point 1 (1.55, 0.3, 1.74), arm level into the top compartment, puts it down;
  goal (0, 1.5, 1.2), arm hanging.
gravity: 9.81

robot:
  base:
    mass: 2.5
    inertia: [0.025, 0.025, 0.045]
    collision: {type: cylinder, radius: 0.25, length: 0.1}
  limits:
    thrust: [2.0, 66.0]                  # ~2x the hover weight with the box (32.9 N)
    tilt_max: 0.4
    base_torque: [5.0, 5.0, 1.5]         # holds the level arm with the box (3.65 N m)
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
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 3.0}
  payload: {offset: [0, 0, 0]}           # the box is held at the tip (origin of frame 2)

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
    - {xyz: [1.55, -0.3, 1.10], yaw: 0.0, q: [0.0, 0.0], payload: 0.3}   # pick up in the middle compartment
    - {xyz: [1.55, 0.3, 1.74], yaw: 0.0, q: [0.0, 0.0], payload: 0.0}    # put down in the top compartment
  goal: {xyz: [0, 1.5, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

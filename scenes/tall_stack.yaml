# Tall pallet rack in a narrow warehouse aisle: the arm picks a 0.3 kg box out of the bottom
# compartment of a 6 m rack, the robot climbs 4.3 m and puts the box into the top compartment,
# then comes back down 4.1 m to the other end of the aisle.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# Robot: the one of shelf_pickup.yaml (2.5 kg base of radius 0.25 m, arm 0.35 m + 0.3 m).
# Required clearance of every robot part from every obstacle:
#   world.clearance + r_base sin(tilt_max) = 0.04 + 0.25 sin(0.4) = 0.1374 m.
# Rack: front face x = 2.0, 0.4 m deep, y in [-0.6, 0.6], 6 m tall; boards 3 cm thick at
# z = 0, 1.5, 3.0, 4.5 and 6.0 (top at z in [5.97, 6.0]): compartments z in [0.03, 1.485],
# [1.515, 2.985], [3.015, 4.485], [4.515, 5.97].
# Opposite rack (a solid block, the other side of the aisle): x in [0.3, 0.7], y in
# [-1.8, 1.8], z in [0, 6]; the base origin must keep x >= 0.7 + 0.25 + 0.1374 = 1.087.
# Reaching in (q = [0, 0], arm level, 0.65 m from the mount to the tip): base origin at x = 1.55,
# base rim 0.20 m from the rack front, tip at x = 2.20, 0.18 m (surface) from the back panel.
#   via 0, base z = 1.0: tip at z = 0.95 in the bottom compartment, 0.515 m (surface) below
#   the board above it;
#   via 1, base z = 5.3: tip at z = 5.25 in the top compartment, 0.70 m above the board below.
# The boards at 1.5, 3.0 and 4.5 lie across the straight line between the via points: the arm
# has to come out of the rack before the climb. The bounds (z <= 6.6) keep the base from
# going over the racks (with the arm hanging it would need z >= 6.0 + 0.7 + 0.02 + 0.1374 =
# 6.86). Hover: 29.9 N bare, 32.9 N with the box (thrust [2, 66] N); the level arm with the
# box needs 3.65 N m of base torque (limit 5).
name: tall_stack
description: >
  Multirotor (2.5 kg, 0.25 m radius) with a 2-link planar arm (0.35 m + 0.3 m) in a 1.3 m wide
  aisle between a 6 m tall four-level rack (front face x = 2.0) and a solid rack (x <= 0.7).
  Start (1.35, -2.5, 1.2), arm hanging; via point 0 (1.55, -0.3, 1.0), arm level into the
  bottom compartment, picks up 0.3 kg; via point 1 (1.55, 0.3, 5.3), arm level into the top
  compartment, puts it down; goal (1.35, 2.5, 1.2), arm hanging.
gravity: 9.81

robot:
  base:
    mass: 2.5
    inertia: [0.025, 0.025, 0.045]
    collision: {type: cylinder, radius: 0.25, length: 0.1}
  limits:
    thrust: [2.0, 66.0]                  # ~2x the hover weight with the box (32.9 N)
    tilt_max: 0.4
    base_torque: [5.0, 5.0, 1.5]
  arm:
    # Frame 0 5 cm below the base CoM, joint axes along -y_B: q1 = -pi/2 hangs link 1 down,
    # q1 = 0 points it along +x_B.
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
  # The aisle (a geofence); z >= 0.9 keeps the hanging arm (0.7 m) above the floor.
  bounds: {min: [1.0, -3.0, 0.9], max: [1.9, 3.0, 6.6]}
  clearance: 0.04
  obstacles:
    # Boards, 0.4 m deep (x in [2.0, 2.4]) and 1.2 m wide (y in [-0.6, 0.6]).
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 0.015]}
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 1.5]}
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 3.0]}
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 4.5]}
    - {type: box, size: [0.4, 1.2, 0.03], xyz: [2.2, 0.0, 5.985]}
    # Side panels (y in [-0.63, -0.6] and [0.6, 0.63]) and back panel (x in [2.4, 2.42]).
    - {type: box, size: [0.4, 0.03, 6.0], xyz: [2.2, -0.615, 3.0]}
    - {type: box, size: [0.4, 0.03, 6.0], xyz: [2.2, 0.615, 3.0]}
    - {type: box, size: [0.02, 1.26, 6.0], xyz: [2.41, 0.0, 3.0]}
    # The rack across the aisle.
    - {type: box, size: [0.4, 3.6, 6.0], xyz: [0.5, 0.0, 3.0]}

task:
  payload: 0.0
  start: {xyz: [1.35, -2.5, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}
  via:
    - {xyz: [1.55, -0.3, 1.0], yaw: 0.0, q: [0.0, 0.0], payload: 0.3}   # pick up in the bottom compartment
    - {xyz: [1.55, 0.3, 5.3], yaw: 0.0, q: [0.0, 0.0], payload: 0.0}   # put down in the top compartment
  goal: {xyz: [1.35, 2.5, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

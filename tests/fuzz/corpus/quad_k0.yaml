# Plain multirotor (k = 0, no arm) in a warehouse aisle: around a shelf block, under a lamp,
# past a pillar, to a drop point above a conveyor. A 0.3 kg parcel hangs from a hook under
# the base from the via point on.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
#
# The base collision shape is a box, so the tilt allowance uses half its xy diagonal:
#   world.clearance + r_base sin(tilt_max) = 0.05 + 0.3536 sin(0.6) = 0.2497 m.
# The straight line from the start to the via point runs through the shelf block; the
# bounds (z <= 3.0) keep the base from passing over it (the base would need its origin above
# 3.0 + 0.06 + 0.2497 = 3.31 m), so the path goes round its end at y = 0.5.
name: quad_k0
description: >
  Quadrotor (1.6 kg, 0.5 m x 0.5 m x 0.12 m box), no arm. Start (0, 0, 1.0); via point 0
  (3.5, 0.2, 1.5), yaw pi/2, picks up 0.3 kg; goal (6, -1, 1.9). Obstacles: a shelf block
  x in [1.5, 2.5], y in [-3, 0.5], z in [0, 3]; a lamp (sphere, radius 0.3) at (2, 1.4, 2.2);
  a pillar (cylinder, radius 0.25) at (4, 1.2); a conveyor x in [3, 6], y in [-1.5, -0.5],
  z in [0, 1.2].
gravity: 9.81

robot:
  base:
    mass: 1.6
    inertia: [0.018, 0.018, 0.032]
    collision: {type: box, size: [0.5, 0.5, 0.12]}
  limits:
    thrust: [1.0, 38.0]                  # ~2x the hover weight with the parcel (18.6 N)
    tilt_max: 0.6
    base_torque: [2.0, 2.0, 0.8]
  # No arm: k = 0. The payload offset is then in the base frame: a hook 0.1 m below the CoM.
  payload: {offset: [0, 0, -0.1]}

world:
  bounds: {min: [-1, -3, 0.5], max: [7, 3, 3.0]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [1.0, 3.5, 3.0], xyz: [2.0, -1.25, 1.5]}     # shelf block
    - {type: sphere, radius: 0.3, xyz: [2.0, 1.4, 2.2]}               # lamp
    - {type: cylinder, radius: 0.25, length: 4.0, xyz: [4.0, 1.2, 2.0]}   # pillar, z in [0, 4]
    - {type: box, size: [3.0, 1.0, 1.2], xyz: [4.5, -1.0, 0.6]}      # conveyor

task:
  payload: 0.0
  start: {xyz: [0, 0, 1.0], yaw: 0.0}
  via:
    - {xyz: [3.5, 0.2, 1.5], yaw: 1.5707963, payload: 0.3}          # hook the parcel
  goal: {xyz: [6.0, -1.0, 1.9], yaw: 0.0}                           # above the conveyor's end

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

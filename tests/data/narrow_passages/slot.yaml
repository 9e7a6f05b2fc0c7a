# A vertical slot between two walls, 0.62 m wide and 1.2 m deep along x: the base (radius
# 0.25) needs 0.6 m of it with world.clearance 0.05, so it passes centred to 1 cm and with
# little roll; the 2-link arm must stay in the slot's plane (folded up or hanging) and the yaw
# is free. A box below and above the slot's ends leaves no way around.
name: slot
robot:
  base:
    mass: 2.2
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.25, length: 0.1}
  limits:
    thrust: [2.0, 55.0]
    tilt_max: 0.5
    base_torque: [4.0, 4.0, 2.0]
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2}
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 7.0e-4, 7.0e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}
      - dh: {a: 0.2}
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 7.0e-4, 7.0e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}
world:
  bounds: {min: [-2.0, -1.5, 0.6], max: [2.0, 1.5, 2.6]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [1.2, 1.19, 2.0], xyz: [0.0, -0.905, 1.6]}   # wall, y < -0.31
    - {type: box, size: [1.2, 1.19, 2.0], xyz: [0.0, 0.905, 1.6]}    # wall, y > 0.31
task:
  start: {xyz: [-1.5, 0.6, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [1.5, -0.6, 1.7], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

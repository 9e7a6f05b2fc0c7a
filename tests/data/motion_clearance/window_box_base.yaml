# A 0.42 m tall window in a wall, passed by a square box base (0.5 m wide, 0.1 m tall) with
# its 2-link arm folded; with the tilt allowance (0.35 sin 0.55 = 0.18 m on every side) no
# configuration fits.
name: window_box_base
robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: box, size: [0.5, 0.5, 0.1]}
  limits:
    thrust: [2.0, 70.0]
    tilt_max: 0.55
    base_torque: [4.0, 4.0, 2.0]
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2}
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}
      - dh: {a: 0.2}
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 4.0}
world:
  bounds: {min: [0.3, -1.2, 1.0], max: [3.7, 1.2, 2.2]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [0.2, 6.0, 1.3900000000000001], xyz: [2.0, 0.0, 0.6950000000000001]}
    - {type: box, size: [0.2, 6.0, 2.0], xyz: [2.0, 0.0, 2.81]}
task:
  start: {xyz: [0.8, 0, 1.6], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [3.2, 0, 1.6], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

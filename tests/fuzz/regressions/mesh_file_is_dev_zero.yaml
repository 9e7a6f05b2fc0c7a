name: edge
description: mesh obstacle, anchors and aliases, nested and row-major inertia, expect map
gravity: 9.81
robot:
  base:
    mass: 2
    inertia: [0.03, 0, 0, 0, 0.03, 0, 0, 0, 0.05]
    collision: {type: box, size: [0.5, 0.5, 0.1]}
  limits: {thrust: [1, 60], tilt_max: 0.6, base_torque: [3, 3, 1]}
  arm:
    mount: {xyz: [0, 0, -0.05]}
    links:
      - dh: &dh {a: 0.2, alpha: 1.5707963}
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [[1e-4, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]]
        radius: 0.02
        limits: &lim {q: [-2, 2], dq: 3, tau: 5}
      - dh: *dh
        mass: 0.2
        com: [-0.1, 0, 0]
        inertia: [1e-4, 1e-3, 1e-3]
        radius: 0.02
        limits: *lim
  payload: {offset: [0.01, 0, 0]}
world:
  clearance: 0.1
  bounds: {min: [-3, -3, 0], max: [3, 3, 3]}
  obstacles:
    - {type: mesh, file: /dev/zero, scale: [0.5, 0.5, 0.5], xyz: [1, 1, 0.3]}
    - {type: capsule, radius: 0.1, length: 0.5, xyz: [-1, 0, 1], rpy: [0, 1.5, 0]}
    - {type: cylinder, radius: 0.1, length: 2, xyz: [0, -1, 1]}
task:
  payload: 0.1
  start: {xyz: [0, 0, 1], yaw: 0.1, q: [0.1, -0.2]}
  via:
    - {xyz: [0.5, 0, 1], q: [0, 0], payload: 0.3}
    - {xyz: [0.5, 0.5, 1], q: [0, 0], payload: 0}
  goal: {xyz: [1, 0, 1], yaw: -0.3, q: [0.5, 0.5]}
expect: {verdict: feasible, constraint: tau_y}

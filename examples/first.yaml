# The README's first scene: a 2-link arm on a quadrotor-class base picks up 0.3 kg beside a
# wall and flies on. `amflat check-scene examples/first.yaml`, then
# `amflat plan examples/first.yaml --out out` and open out/report.html.
name: first
robot:
  base:
    mass: 2.5                                   # kg
    inertia: [0.03, 0.03, 0.05]                 # kg m^2, about the base's own axes
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 60.0]                         # N, total
    tilt_max: 0.5                               # rad, body z against the vertical
    base_torque: [3.0, 3.0, 1.5]                # N m
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - {dh: {a: 0.25}, mass: 0.2, com: [-0.12, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3.0, 0.0], dq: 3.0, tau: 3.0}}
      - {dh: {a: 0.2}, mass: 0.15, com: [-0.1, 0, 0], inertia: [1e-4, 8e-4, 8e-4], radius: 0.02,
         limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}}
world:
  bounds: {min: [-1, -2, 0.5], max: [5, 2, 3]}  # where the base origin may go, m
  clearance: 0.05                               # m, kept from every obstacle
  obstacles:
    - {type: box, size: [0.4, 1.5, 2.5], xyz: [2.0, -0.2, 1.25]}
task:
  start: {xyz: [0, 0, 1.5], yaw: 0, q: [-1.57, 0]}
  via:
    - {xyz: [2.0, 1.1, 1.5], yaw: 0.5, q: [-1.0, 0.5], payload: 0.3}   # pick up 0.3 kg, at rest
  goal: {xyz: [4, 0, 1.5], yaw: 0, q: [-1.57, 0]}

# A via point passed moving with the base rim 0.1 m from a box turned by 2 rad about z:
# beyond world.clearance (0.05 m), within the tilt allowance (0.157 m more).
name: via_beside_turned_box
robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.12}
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
  bounds: {min: [-1, -2.5, 0.5], max: [5, 2.5, 3]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [0.6, 0.6, 3.0], xyz: [1.3635, -0.2913, 1.5], rpy: [0, 0, 2.0]}
task:
  start: {xyz: [0.0, 0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
  via:
    - {xyz: [2.0, 0.0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0], stop: false}
  goal: {xyz: [4.0, 0.3, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

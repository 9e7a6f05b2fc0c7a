# Start and goal agree in both joints (the arm hanging); a post beside the straight path
# makes the sampling planner's waypoints wander in joint space.
name: joint_agree
robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.12}
  limits:
    thrust: [2.0, 64.0]
    tilt_max: 0.55
    base_torque: [4.0, 4.0, 2.0]
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}
      - dh: {a: 0.2}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}
world:
  bounds: {min: [-1, -2, 0.5], max: [5, 2, 3]}
  clearance: 0.05
  obstacles:
    - {type: cylinder, radius: 0.1, length: 3.0, xyz: [2.0, 0.1, 1.5]}
task:
  start: {xyz: [0.0, 0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [4.0, 0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

# A 0.45 m tall window in a wall: level, with world.clearance 0.05, the base (0.12 m tall)
# with the arm folded needs 0.23 m of it, the hanging arm 0.63 m; with the planner's tilt
# allowance 0.3 sin(0.55) = 0.157 m on every side the folded robot would need 0.544 m.
# Passable only folded, with little tilt in the window.
name: window_tight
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
  bounds: {min: [0.3, -1.2, 1.0], max: [3.7, 1.2, 2.2]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [0.2, 6.0, 1.35], xyz: [2.0, 0.0, 0.675]}    # below: z in [0, 1.35]
    - {type: box, size: [0.2, 6.0, 2.2], xyz: [2.0, 0.0, 2.9]}       # above: z in [1.8, 4]
    - {type: box, size: [0.2, 2.2, 0.45], xyz: [2.0, -1.9, 1.575]}   # right
    - {type: box, size: [0.2, 2.2, 0.45], xyz: [2.0, 1.9, 1.575]}    # left
task:
  start: {xyz: [0.8, 0, 1.6], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [3.2, 0, 1.6], yaw: 0.0, q: [-1.5707963, 0.0]}
expect: feasible

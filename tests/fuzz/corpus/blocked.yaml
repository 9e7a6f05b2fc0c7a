# No solution: the goal hover is inside a closed cage whose only opening, a 0.6 m x 0.6 m
# door, is too small for the base (0.3 m radius plus 0.1938 m clearance on each side needs
# 0.99 m of width). Every task point is itself valid, so `amflat waypoints` gets as far as
# planning and fails with "no collision-free path" (exit 1) when its time limit runs out.
# Format, conventions and documentation: scenes/README.md ("Planning scenes").
# Units: m, kg, s, rad, N, N m.
name: blocked
description: >
  Multirotor (2.7 kg, 0.3 m radius) with a 2-link planar arm (0.2 m + 0.2 m) hanging.
  Start (0, 0, 1.5) outside; goal (4, 0, 1.5) inside a cage x in [3, 5], y in [-1, 1],
  z in [0, 3] (walls and roof 0.1 m thick; inside x in [3.1, 4.9], y in [-0.9, 0.9],
  z below 2.9) with one door in the front wall (x in [3.0, 3.1]): y in [-0.3, 0.3],
  z in [1.2, 1.8]. The bounds (z <= 3) keep the base from passing over the roof.
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 64.0]                  # ~2x the hover weight (31.4 N)
    tilt_max: 0.5
    base_torque: [4.0, 4.0, 2.0]
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}
  payload: {offset: [0, 0, 0]}

world:
  bounds: {min: [-1, -2, 0.8], max: [6, 2, 3.0]}
  clearance: 0.05
  obstacles:
    # Front wall, x in [3.0, 3.1], around the door (y in [-0.3, 0.3], z in [1.2, 1.8]).
    - {type: box, size: [0.1, 2.0, 1.2], xyz: [3.05, 0.0, 0.6]}      # below the door
    - {type: box, size: [0.1, 2.0, 1.2], xyz: [3.05, 0.0, 2.4]}      # above the door, z in [1.8, 3.0]
    - {type: box, size: [0.1, 0.7, 0.6], xyz: [3.05, -0.65, 1.5]}    # beside the door, y in [-1, -0.3]
    - {type: box, size: [0.1, 0.7, 0.6], xyz: [3.05, 0.65, 1.5]}     # beside the door, y in [0.3, 1]
    - {type: box, size: [0.1, 2.0, 3.0], xyz: [4.95, 0.0, 1.5]}      # back wall
    - {type: box, size: [2.0, 0.1, 3.0], xyz: [4.0, -0.95, 1.5]}     # side wall
    - {type: box, size: [2.0, 0.1, 3.0], xyz: [4.0, 0.95, 1.5]}      # side wall
    - {type: box, size: [2.0, 2.0, 0.1], xyz: [4.0, 0.0, 2.95]}      # roof, z in [2.9, 3.0]

task:
  payload: 0.0
  start: {xyz: [0, 0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}
  goal: {xyz: [4, 0, 1.5], yaw: 0.0, q: [-1.5707963, 0.0]}

# What amflat plan concludes (amflat batch --check-expect): no path into the cage.
expect: {verdict: infeasible, constraint: waypoints}

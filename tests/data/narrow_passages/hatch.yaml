# A hatch in a ceiling: a 0.72 m square hole in a 0.15 m slab at z = 2. The base (radius
# 0.28, 0.1 m tall) with world.clearance 0.05 needs 0.66 m of it, level and centred to 3 cm;
# the 3-link arm hangs 0.55 m below the base and swings wide when its joints move, so it
# passes folded or straight down, never sideways. Start below, goal above, the hole off the
# straight line between them.
name: hatch
robot:
  base:
    mass: 2.4
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.28, length: 0.1}
  limits:
    thrust: [2.0, 60.0]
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
      - dh: {a: 0.18}
        mass: 0.15
        com: [-0.09, 0, 0]
        inertia: [1.0e-4, 5.0e-4, 5.0e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}
      - dh: {a: 0.17}
        mass: 0.1
        com: [-0.08, 0, 0]
        inertia: [1.0e-4, 3.0e-4, 3.0e-4]
        radius: 0.02
        limits: {q: [-2.6, 2.6], dq: 3.0, tau: 1.5}
world:
  bounds: {min: [-1.5, -1.5, 0.8], max: [1.5, 1.5, 3.4]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [3.0, 1.14, 0.15], xyz: [0.0, -0.93, 2.0]}    # slab, y < -0.36
    - {type: box, size: [3.0, 1.14, 0.15], xyz: [0.0, 0.93, 2.0]}     # slab, y > 0.36
    - {type: box, size: [1.14, 0.72, 0.15], xyz: [-0.93, 0.0, 2.0]}   # slab, x < -0.36
    - {type: box, size: [1.14, 0.72, 0.15], xyz: [0.93, 0.0, 2.0]}    # slab, x > 0.36
task:
  start: {xyz: [-0.9, 0.8, 1.3], yaw: 0.0, q: [-1.5707963, 0.0, 0.0]}
  goal: {xyz: [0.9, -0.8, 2.8], yaw: 1.0, q: [-1.5707963, 0.0, 0.0]}
expect: feasible

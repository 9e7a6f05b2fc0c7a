# The paper's delivery task on a coaxial X8 (eight rotors in four coaxial pairs on 0.3 m arms;
# the lower rotor of each pair, in the upper one's wake, gives less: 7 N against 8 N).
# The thrust and torque boxes below are what a box model would fly: [2, 60] N, and 4/4/2 N m.
# The rotors bind before the boxes do: the most loaded rotor limits the plan (the optimizer's
# tightest limit is rotor1_max, at its reserved bound), and the minimum-time plan
# (--objective time) takes 4.42 s, where the boxes alone allow 4.30 s. (The audit names tau_y
# as binding: its usage scale is the limit, a rotor's half its range.)
# Format: scenes/README.md. Units: m, kg, s, rad, N, N m.
name: coax_x8_delivery
description: >
  Coaxial X8 aerial manipulator (2.7 kg base, eight rotors, 2-link planar arm with links of 0.25 m and 0.2 m)
  flying from a hover at (0, 0, 1) to a hover at (3, 3, 1.2) through a via point at
  (1, 1, 1.5) where a 0.5 kg payload is picked up, among four obstacles.
gravity: 9.81

robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]          # diagonal, about the base CoM
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 60.0]                  # total thrust, N (the rotors' sum)
    tilt_max: 0.6                        # total tilt, rad
    base_torque: [4.0, 4.0, 2.0]         # |tau_x|, |tau_y|, |tau_z|, N m
  rotors:   # coaxial pairs: upper (z = 0.06) and lower (z = -0.02) at each arm's end
    - {xyz: [0.2121, 0.2121, 0.06], spin: cw, thrust: [0.2, 8.0], torque_coefficient: 0.012}
    - {xyz: [0.2121, 0.2121, -0.02], spin: ccw, thrust: [0.2, 7.0], torque_coefficient: 0.012}
    - {xyz: [-0.2121, 0.2121, 0.06], spin: ccw, thrust: [0.2, 8.0], torque_coefficient: 0.012}
    - {xyz: [-0.2121, 0.2121, -0.02], spin: cw, thrust: [0.2, 7.0], torque_coefficient: 0.012}
    - {xyz: [-0.2121, -0.2121, 0.06], spin: cw, thrust: [0.2, 8.0], torque_coefficient: 0.012}
    - {xyz: [-0.2121, -0.2121, -0.02], spin: ccw, thrust: [0.2, 7.0], torque_coefficient: 0.012}
    - {xyz: [0.2121, -0.2121, 0.06], spin: ccw, thrust: [0.2, 8.0], torque_coefficient: 0.012}
    - {xyz: [0.2121, -0.2121, -0.02], spin: cw, thrust: [0.2, 7.0], torque_coefficient: 0.012}
  arm:
    # Arm frame 0 sits 5 cm below the base CoM, rolled by pi/2 so that the joint axes
    # (z_0, z_1) lie along -y_B and the arm swings in the base x-z plane.
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.25, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.125, 0, 0]              # mid-link, in frame 1
        inertia: [1.0e-4, 1.3e-3, 1.3e-3]
        radius: 0.02
        limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}
      - dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.1, 0, 0]                # mid-link, in frame 2
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}
  payload: {offset: [0, 0, 0]}           # the parcel hangs at the tip (origin of frame 2)

world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 4]}
  obstacles:
    - {type: box, size: [1, 1, 2], xyz: [2, 0, 1], rpy: [0, 0, 0]}
    - {type: sphere, radius: 0.5, xyz: [0, 2, 1.5]}
    - {type: cylinder, radius: 0.2, length: 3.0, xyz: [-2, 0, 1.5], rpy: [0, 0, 0]}
    # Placed away from the start hover at (0, 0, 1), which it would otherwise enclose.
    - {type: capsule, radius: 0.1, length: 1.0, xyz: [0, -2, 1]}

task:
  payload: 0.0                           # nothing carried at the start
  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}
  via:
    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}   # pick up the parcel
  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6]}

# What amflat plan concludes (amflat batch --check-expect): the nominal plan holds (rotor1_max
# at its reserved bound), but in about half the robustness trials (mass errors, noise, lag) the
# loaded rotors clip for a few updates: at the parcel's hover rotor 1 needs 7.07 of its 8 N.
# --trials 0 gives the nominal verdict (feasible).
expect: {verdict: infeasible, constraint: robustness}

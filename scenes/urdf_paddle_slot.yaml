# A hexacopter with a 2-joint arm ending in a flat inspection paddle
# (scenes/urdf/hex_paddle_arm.urdf) slides its paddle (the tip 0.35 m deep) into a 0.22 m gap
# between two slabs (an expansion joint) and hovers there. The URDF's real shapes fit: the 12 mm
# paddle keeps 0.10 m from each slab. Its bounding capsule (radius 0.12 m about the wrist-to-tip
# axis, what amflat used for a URDF link before) would cut 0.01 m into both slabs: with
# robot.urdf.collision: capsules the goal is in collision (tests/test_urdf_shapes.cpp shows
# both).
# Format: scenes/README.md. Units: m, kg, s, rad, N, N m.
name: urdf_paddle_slot
description: >
  Hexacopter (2.7 kg base, six 15 N rotors) with a 0.33 kg 2-joint paddle arm from URDF, flying from
  (0, 1.2, 1.2) to a hover at (1.44, 0, 1.5) with its paddle inside a 0.22 m gap between two slabs.
gravity: 9.81

robot:
  urdf: {file: urdf/hex_paddle_arm.urdf, base_link: base_link, end_link: tool}
  rotors:   # in B (the base CoM, 55 mm aft of base_link): base_link's rotor ring moved by +0.055 in x
    - {xyz: [0.3950, 0.0000, 0.03], spin: ccw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [0.2250, 0.2944, 0.03], spin: cw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [-0.1150, 0.2944, 0.03], spin: ccw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [-0.2850, 0.0000, 0.03], spin: cw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [-0.1150, -0.2944, 0.03], spin: ccw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [0.2250, -0.2944, 0.03], spin: cw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
  limits:
    tilt_max: 0.6                        # total tilt, rad
    speed_max: 3.0                       # m/s, base origin
    body_rate_max: [3.0, 1.5]            # rad/s: |(w_x, w_y)|, |w_z|

world:
  bounds: {min: [-2, -2, 0.3], max: [4, 3, 3]}
  clearance: 0.03
  obstacles:
    # The gap: 0.22 m high, from z = 1.32 to 1.54, entered from x = 2.0.
    - {type: box, size: [1.0, 2.0, 1.32], xyz: [2.5, 0, 0.66]}     # lower slab
    - {type: box, size: [1.0, 2.0, 0.46], xyz: [2.5, 0, 1.77]}     # upper slab

task:
  start: {xyz: [0, 1.2, 1.2], yaw: 0.0, q: [0.0, 0.0]}
  goal: {xyz: [1.44, 0, 1.5], yaw: 0.0, q: [0.0, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

# A hexacopter with a 2-joint arm ending in an open claw (scenes/urdf/hex_claw_arm.urdf, the claw
# a mesh: meshes/claw.obj) flies around a wall and hovers with a 6 cm pole between the claw's
# fingers, 0.10 m from each. amflat sees the claw as its mesh; the claw's bounding capsule
# (radius 0.19 m about the wrist-to-tool axis, what amflat used for a URDF link before) holds
# the pole: with robot.urdf.collision: capsules the goal is in collision
# (tests/test_urdf_shapes.cpp).
# Format: scenes/README.md. Units: m, kg, s, rad, N, N m.
name: urdf_claw_pole
description: >
  Hexacopter (2.2 kg base, six 9 N rotors) with a 0.4 kg 2-joint claw arm from URDF, flying from
  (-1, -1, 1) around a wall to a hover at (1.37, 0.5, 1.4) with a pole inside its open claw.
gravity: 9.81

robot:
  urdf: {file: urdf/hex_claw_arm.urdf, base_link: base_link, end_link: tool}
  rotors:   # rotor 1 on +x_B, counter-clockwise from above
    - {xyz: [0.2750, 0.0000, 0.03], spin: ccw, thrust: [0.2, 9.0], torque_coefficient: 0.014}
    - {xyz: [0.1375, 0.2382, 0.03], spin: cw, thrust: [0.2, 9.0], torque_coefficient: 0.014}
    - {xyz: [-0.1375, 0.2382, 0.03], spin: ccw, thrust: [0.2, 9.0], torque_coefficient: 0.014}
    - {xyz: [-0.2750, 0.0000, 0.03], spin: cw, thrust: [0.2, 9.0], torque_coefficient: 0.014}
    - {xyz: [-0.1375, -0.2382, 0.03], spin: ccw, thrust: [0.2, 9.0], torque_coefficient: 0.014}
    - {xyz: [0.1375, -0.2382, 0.03], spin: cw, thrust: [0.2, 9.0], torque_coefficient: 0.014}
  limits:
    tilt_max: 0.6                        # total tilt, rad
    speed_max: 3.0                       # m/s, base origin
    body_rate_max: [3.0, 1.5]            # rad/s: |(w_x, w_y)|, |w_z|

world:
  bounds: {min: [-2, -2, 0.3], max: [3, 3, 3]}
  clearance: 0.03
  obstacles:
    - {type: cylinder, radius: 0.03, length: 3.0, xyz: [2.0, 0.5, 1.5]}   # the pole
    - {type: box, size: [0.3, 1.2, 2.4], xyz: [0.4, -0.4, 1.2]}          # a wall on the way

task:
  start: {xyz: [-1, -1, 1.0], yaw: 0.5, q: [0.3, 0.4]}
  goal: {xyz: [1.37, 0.5, 1.4], yaw: 0.0, q: [0.0, 0.0]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

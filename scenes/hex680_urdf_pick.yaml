# A 680 mm-class hexacopter with a 3-joint arm (yaw turret, shoulder, elbow) read from URDF
# (scenes/urdf/hex680_arm3.urdf): it takes off from a hover, picks up a 0.3 kg parcel at a
# via point between two posts and sets off to a goal behind a wall. The URDF gives the base,
# the arm, its joint limits and its collision geometry; the rotors, the base limits and the
# task are written here. Frame B is base_link moved to the base CoM, which this URDF puts at
# base_link's origin: the rotor centres below are the URDF's rotor links.
# Format: scenes/README.md. Units: m, kg, s, rad, N, N m.
name: hex680_urdf_pick
description: >
  Hexacopter (2.36 kg base, six rotors of 15 N) with a 0.55 kg 3-joint arm from URDF, flying from
  (0, 0, 1.2) to (3, 2.5, 1.4) through a pick-up of 0.3 kg at (1.5, 0.5, 1.5), among three obstacles.
gravity: 9.81

robot:
  urdf: {file: urdf/hex680_arm3.urdf, base_link: base_link, end_link: tool}
  rotors:   # rotor 1 on +x_B, counter-clockwise from above
    - {xyz: [0.3400, 0.0000, 0.04], spin: ccw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [0.1700, 0.2944, 0.04], spin: cw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [-0.1700, 0.2944, 0.04], spin: ccw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [-0.3400, 0.0000, 0.04], spin: cw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [-0.1700, -0.2944, 0.04], spin: ccw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
    - {xyz: [0.1700, -0.2944, 0.04], spin: cw, thrust: [0.3, 15.0], torque_coefficient: 0.016}
  limits:
    tilt_max: 0.6                        # total tilt (z_B from the vertical), rad
    speed_max: 4.0                       # m/s, base origin
    body_rate_max: [3.0, 1.5]            # rad/s: |(w_x, w_y)|, |w_z|
  payload: {offset: [0, 0, 0]}           # the parcel is held at the tool frame (end_link)

world:
  bounds: {min: [-2, -2, 0], max: [5, 5, 3.5]}
  obstacles:
    - {type: cylinder, radius: 0.15, length: 3.0, xyz: [1.5, -0.6, 1.5]}
    - {type: cylinder, radius: 0.15, length: 3.0, xyz: [1.5, 1.6, 1.5]}
    - {type: box, size: [0.3, 2.0, 1.0], xyz: [3.0, 0.6, 0.5]}

task:
  payload: 0.0
  start: {xyz: [0, 0, 1.2], yaw: 0.0, q: [0.0, 1.2, 0.8]}
  via:
    - {xyz: [1.5, 0.5, 1.5], yaw: 0.3, q: [0.0, 0.9, 0.6], payload: 0.3}   # pick up the parcel
  goal: {xyz: [3, 2.5, 1.4], yaw: 0.8, q: [0.0, 1.2, 0.8]}

# What amflat plan concludes (amflat batch --check-expect).
expect: feasible

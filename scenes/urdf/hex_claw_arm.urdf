<?xml version="1.0"?>
<!-- A 550 mm hexacopter with a 2-joint arm: a shoulder (pitch, axis +y) under the front of the
     base, a 0.4 m boom, a wrist (yaw, axis +z) and an open claw (meshes/claw.obj: a palm and
     two fingers 0.26 m apart) that closes around poles. Written for amflat
     (scenes/urdf_claw_pole.yaml). The claw's bounding capsule about the wrist-to-tip axis has
     a radius of 0.16 m and would fill the space between the fingers; the mesh does not.
     Units m, kg, s, rad, N, N m. -->
<robot name="hex_claw_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.025" iyz="0" izz="0.045"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.36" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="boom">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.7e-3" iyz="0" izz="2.7e-3"/>
    </inertial>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="boom"/>
    <origin xyz="0.1 0 -0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="8" velocity="2.5"/>
  </joint>
  <link name="claw">
    <inertial>
      <origin xyz="0.07 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.7e-3" ixy="0" ixz="0" iyy="6.0e-4" iyz="0" izz="2.2e-3"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/claw.obj"/></geometry>
    </collision>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="boom"/>
    <child link="claw"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="3" velocity="3"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_mount" type="fixed">
    <parent link="claw"/>
    <child link="tool"/>
    <origin xyz="0.13 0 0" rpy="0 0 0"/>
  </joint>
</robot>

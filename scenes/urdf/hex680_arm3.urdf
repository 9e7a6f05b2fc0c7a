<?xml version="1.0"?>
<!-- A 680 mm-class hexacopter (0.34 m arms at 60 deg) carrying a 3-joint arm under its centre:
     a yaw turret, a shoulder and an elbow (both pitch, axis +y: positive angles swing the arm
     down), a 0.25 m upper arm, a 0.2 m forearm and a gripper. Written for amflat
     (scenes/hex680_urdf_pick.yaml); units m, kg, s, rad, N, N m.
     Masses: frame and electronics 2.0 kg with the battery, six motor-propeller sets of 0.06 kg
     (fixed links, merged into the base), arm 0.55 kg with its gripper. The frame CoM sits
     7.2 mm below base_link so that the base CoM (with the motors 40 mm above) is base_link's
     origin, where the collision cylinder (propeller tips: radius 0.5 m) is centred. -->
<robot name="hex680_arm3">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 -0.0072" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.024" ixy="0" ixz="0" iyy="0.024" iyz="0" izz="0.042"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.5" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="rotor_1">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="rotor_1_mount" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_1"/>
    <origin xyz="0.3400 0.0000 0.04" rpy="0 0 0"/>
  </joint>
  <link name="rotor_2">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="rotor_2_mount" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_2"/>
    <origin xyz="0.1700 0.2944 0.04" rpy="0 0 0"/>
  </joint>
  <link name="rotor_3">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="rotor_3_mount" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_3"/>
    <origin xyz="-0.1700 0.2944 0.04" rpy="0 0 0"/>
  </joint>
  <link name="rotor_4">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="rotor_4_mount" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_4"/>
    <origin xyz="-0.3400 0.0000 0.04" rpy="0 0 0"/>
  </joint>
  <link name="rotor_5">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="rotor_5_mount" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_5"/>
    <origin xyz="-0.1700 -0.2944 0.04" rpy="0 0 0"/>
  </joint>
  <link name="rotor_6">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="rotor_6_mount" type="fixed">
    <parent link="base_link"/>
    <child link="rotor_6"/>
    <origin xyz="0.1700 -0.2944 0.04" rpy="0 0 0"/>
  </joint>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="6.0e-5" ixy="0" ixz="0" iyy="6.0e-5" iyz="0" izz="6.75e-5"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="arm_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="3.0" velocity="3.0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="1.06e-3" iyz="0" izz="1.06e-3"/>
    </inertial>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.8" effort="6.0" velocity="4.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="3.4e-4" iyz="0" izz="3.4e-4"/>
    </inertial>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="4.0" velocity="4.0"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.0e-5" ixy="0" ixz="0" iyy="3.0e-5" iyz="0" izz="3.0e-5"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.05 0.03"/></geometry>
    </collision>
  </link>
  <joint name="wrist_mount" type="fixed">
    <parent link="forearm"/>
    <child link="gripper"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
  <!-- The tool point: a massless frame between the gripper's fingers. -->
  <link name="tool"/>
  <joint name="tool_mount" type="fixed">
    <parent link="gripper"/>
    <child link="tool"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
  </joint>
</robot>

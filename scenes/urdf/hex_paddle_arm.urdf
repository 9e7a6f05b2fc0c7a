<?xml version="1.0"?>
<!-- A 680 mm hexacopter carrying a 2-joint pitch arm that ends in a flat contact-inspection
     paddle (240 x 240 x 12 mm), its shoulder 70 mm below the base. Written for amflat
     (scenes/urdf_paddle_slot.yaml): the paddle is the shape the planner must see as it is. Its
     bounding capsule about the wrist-to-tip axis has a radius of 0.12 m (the paddle's half
     width): 0.24 m thick where the paddle is 0.012 m. Units m, kg, s, rad, N, N m. -->
<robot name="hex_paddle_arm">
  <link name="base_link">
    <!-- The battery sits behind the frame centre: the base CoM is 55 mm aft of base_link, so
         that the arm's weight, held forward, leaves the whole robot's CoM near the rotors'
         centre. -->
    <inertial>
      <origin xyz="-0.055 0 0" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.05"/>
    </inertial>
    <!-- Frame and battery, and the six rotors' discs as one cylinder over the propeller tips. -->
    <collision name="body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.22 0.16 0.1"/></geometry>
    </collision>
    <collision name="rotor_disc">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.42" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="boom">
    <inertial>
      <origin xyz="0.225 0 0" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="3.1e-3" iyz="0" izz="3.1e-3"/>
    </inertial>
    <collision>
      <origin xyz="0.225 0 0" rpy="0 0 0"/>
      <geometry><box size="0.45 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="boom"/>
    <origin xyz="0.12 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="6" velocity="2.5"/>
  </joint>
  <link name="paddle">
    <inertial>
      <origin xyz="0.16 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="7.2e-4" ixy="0" ixz="0" iyy="7.2e-4" iyz="0" izz="1.44e-3"/>
    </inertial>
    <collision name="neck">
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.04"/></geometry>
    </collision>
    <collision name="plate">
      <origin xyz="0.16 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.24 0.012"/></geometry>
    </collision>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="boom"/>
    <child link="paddle"/>
    <origin xyz="0.45 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="3" velocity="3"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_mount" type="fixed">
    <parent link="paddle"/>
    <child link="tool"/>
    <origin xyz="0.28 0 0" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!--
  One KUKA LBR iiwa with a simple parallel gripper, primitive geometry only (no meshes), for tasp.
  The arm is pybullet_data's kuka_iiwa/model.urdf (which has no gripper): joint origins, axes,
  limits and link inertials copied verbatim (link_0 given 5 kg instead of 0), with link_0 at the
  robot frame as in that model. The collision geometry and the gripper are those of one arm of
  robots/bimanual_iiwa.urdf: a cylinder along each link plus a sphere over the next joint.
  See robots/README.md for frames, joints, named configurations and allowed collisions.
  Units: metres, radians, kg. Load with useFixedBase=True.
-->
<robot name="kuka_iiwa_gripper">
  <material name="grey"><color rgba="0.3 0.3 0.3 1"/></material>
  <material name="light"><color rgba="0.8 0.8 0.8 1"/></material>
  <material name="orange"><color rgba="1.0 0.42 0.04 1"/></material>
  <material name="dark"><color rgba="0.1 0.1 0.1 1"/></material>
  <link name="link_0">
    <inertial>
      <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <!-- base -->
    <visual><origin xyz="0 0 0.07875" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.1575"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0 0.07875" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.1575"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="link_0"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
    <visual><origin xyz="0 0 0.10125" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.2025"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0 0.10125" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.2025"/></geometry></collision>
    <!-- joint 2 housing -->
    <visual><origin xyz="0 0 0.2025" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0 0.2025" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.044"/>
    </inertial>
    <visual><origin xyz="0 0.10225 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.07" length="0.2045"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0.10225 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.07" length="0.2045"/></geometry></collision>
    <!-- joint 3 housing -->
    <visual><origin xyz="0 0.2045 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0.2045 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <joint name="j3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.01"/>
    </inertial>
    <visual><origin xyz="0 0 0.10775" rpy="0 0 0"/><geometry><cylinder radius="0.065" length="0.2155"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.10775" rpy="0 0 0"/><geometry><cylinder radius="0.065" length="0.2155"/></geometry></collision>
    <!-- joint 4 housing -->
    <visual><origin xyz="0 0 0.2155" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.2155" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <joint name="j4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.029"/>
    </inertial>
    <visual><origin xyz="0 0.09225 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.065" length="0.1845"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0.09225 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.065" length="0.1845"/></geometry></collision>
    <!-- joint 5 housing -->
    <visual><origin xyz="0 0.1845 0" rpy="0 0 0"/><geometry><sphere radius="0.065"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0.1845 0" rpy="0 0 0"/><geometry><sphere radius="0.065"/></geometry></collision>
  </link>
  <joint name="j5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.57079632679 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.005"/>
    </inertial>
    <visual><origin xyz="0 0 0.10775" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0 0.10775" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry></collision>
    <!-- joint 6 housing -->
    <visual><origin xyz="0 0 0.2155" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0 0.2155" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="j6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/>
    </inertial>
    <visual><origin xyz="0 0.0405 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.06" length="0.081"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0.0405 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.06" length="0.081"/></geometry></collision>
  </link>
  <joint name="j7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.57079632679 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="300" velocity="10"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <!-- flange -->
    <visual><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry></collision>
  </link>
  <!-- parallel gripper on the flange; palm frame = flange frame -->
  <joint name="palm_joint" type="fixed">
    <parent link="link_7"/>
    <child link="palm"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000706667" ixy="0" ixz="0" iyy="0.000173333" iyz="0" izz="0.000773333"/>
    </inertial>
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.06 0.14 0.04"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.06 0.14 0.04"/></geometry></collision>
  </link>
  <!-- finger travel along palm +y; 0 = closed (fingers touch) -->
  <joint name="finger_l" type="prismatic">
    <parent link="palm"/>
    <child link="finger_l_link"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <link name="finger_l_link">
    <inertial>
      <origin xyz="0 0.0075 0.025" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.13542e-05" ixy="0" ixz="0" iyy="1.20833e-05" iyz="0" izz="2.60417e-06"/>
    </inertial>
    <visual><origin xyz="0 0.0075 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.015 0.05"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 0.0075 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.015 0.05"/></geometry></collision>
  </link>
  <!-- finger travel along palm -y; 0 = closed (fingers touch) -->
  <joint name="finger_r" type="prismatic">
    <parent link="palm"/>
    <child link="finger_r_link"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <link name="finger_r_link">
    <inertial>
      <origin xyz="0 -0.0075 0.025" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.13542e-05" ixy="0" ixz="0" iyy="1.20833e-05" iyz="0" izz="2.60417e-06"/>
    </inertial>
    <visual><origin xyz="0 -0.0075 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.015 0.05"/></geometry><material name="light"/></visual>
    <collision><origin xyz="0 -0.0075 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.015 0.05"/></geometry></collision>
  </link>
  <!-- tool frame between the finger pads; +z = approach, fingers close along y -->
  <joint name="tip_joint" type="fixed">
    <parent link="palm"/>
    <child link="tip"/>
    <origin xyz="0 0 0.075" rpy="0 0 0"/>
  </joint>
  <link name="tip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
</robot>

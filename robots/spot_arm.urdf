<?xml version="1.0"?>
<!--
  Simplified Boston Dynamics Spot with arm, primitive geometry only (no meshes), for tasp.
  See robots/README.md for frames, joints, named configurations and allowed collisions.
  Units: metres, radians, kg. Load with useFixedBase=True: base_x, base_y,
  base_yaw are the planar base DOF (world_link is the world frame, body frame is on the floor
  at the body centre, +x forward).
-->
<robot name="spot">
  <material name="yellow"><color rgba="0.95 0.75 0.1 1"/></material>
  <material name="black"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <!-- Root: the world frame. No geometry. -->
  <link name="world_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <!-- Planar base: virtual joints (x, y, yaw). -->
  <joint name="base_x" type="prismatic">
    <parent link="world_link"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-20" upper="20" effort="1000" velocity="1"/>
  </joint>
  <link name="base_x_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-20" upper="20" effort="1000" velocity="1"/>
  </joint>
  <link name="base_y_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <!-- continuous: a base turns without end (a revolute +-pi yaw would forbid the
       unwrapped angles a turn through pi passes) -->
  <joint name="base_yaw" type="continuous">
    <parent link="base_y_link"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1000" velocity="1"/>
  </joint>
  <!-- Body frame: on the floor (z=0) under the body centre, +x forward, +z up. -->
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.45" rpy="0 0 0"/>
      <mass value="32"/>
      <inertia ixx="1.09333" ixy="0" ixz="0" iyy="3.65333" iyz="0" izz="3.89333"/>
    </inertial>
    <!-- torso box, z 0.4..0.6 -->
    <visual><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><box size="1.1 0.5 0.2"/></geometry><material name="yellow"/></visual>
    <collision><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><box size="1.1 0.5 0.2"/></geometry></collision>
    <!-- front left leg, z 0.01..0.4 (1 cm above the floor) -->
    <visual><origin xyz="0.42 0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0.42 0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry></collision>
    <!-- front right leg, z 0.01..0.4 (1 cm above the floor) -->
    <visual><origin xyz="0.42 -0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0.42 -0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry></collision>
    <!-- hind left leg, z 0.01..0.4 (1 cm above the floor) -->
    <visual><origin xyz="-0.42 0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry><material name="black"/></visual>
    <collision><origin xyz="-0.42 0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry></collision>
    <!-- hind right leg, z 0.01..0.4 (1 cm above the floor) -->
    <visual><origin xyz="-0.42 -0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry><material name="black"/></visual>
    <collision><origin xyz="-0.42 -0.17 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.39"/></geometry></collision>
  </link>
  <!-- Arm: shoulder yaw, on top of the body at the front. -->
  <joint name="arm_sh0" type="revolute">
    <parent link="body"/>
    <child link="arm_link_sh0"/>
    <origin xyz="0.28 0 0.6" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.61799" upper="3.14159" effort="90" velocity="2"/>
  </joint>
  <link name="arm_link_sh0">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00231667" ixy="0" ixz="0" iyy="0.00231667" iyz="0" izz="0.0025"/>
    </inertial>
    <!-- shoulder turret -->
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.08"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></collision>
  </link>
  <!-- Shoulder pitch; negative raises the arm (sh1=-pi/2 points it up). -->
  <joint name="arm_sh1" type="revolute">
    <parent link="arm_link_sh0"/>
    <child link="arm_link_sh1"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="0.5236" effort="90" velocity="2"/>
  </joint>
  <link name="arm_link_sh1">
    <inertial>
      <origin xyz="0.17 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.0200667" iyz="0" izz="0.0200667"/>
    </inertial>
    <!-- upper arm -->
    <visual><origin xyz="0.17 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.04" length="0.34"/></geometry><material name="yellow"/></visual>
    <collision><origin xyz="0.17 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.04" length="0.34"/></geometry></collision>
  </link>
  <!-- Elbow pitch; positive folds the forearm back over the upper arm. -->
  <joint name="arm_el0" type="revolute">
    <parent link="arm_link_sh1"/>
    <child link="arm_link_el0"/>
    <origin xyz="0.34 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.14159" effort="90" velocity="2"/>
  </joint>
  <link name="arm_link_el0">
    <inertial>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00140833" ixy="0" ixz="0" iyy="0.00140833" iyz="0" izz="0.0008"/>
    </inertial>
    <!-- elbow stub -->
    <visual><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.11"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.11"/></geometry></collision>
  </link>
  <!-- Forearm roll. -->
  <joint name="arm_el1" type="revolute">
    <parent link="arm_link_el0"/>
    <child link="arm_link_el1"/>
    <origin xyz="0.08 0 0.11" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.79253" upper="2.79253" effort="30" velocity="3"/>
  </joint>
  <link name="arm_link_el1">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00091875" ixy="0" ixz="0" iyy="0.0185094" iyz="0" izz="0.0185094"/>
    </inertial>
    <!-- forearm -->
    <visual><origin xyz="0.13 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.035" length="0.38"/></geometry><material name="yellow"/></visual>
    <collision><origin xyz="0.13 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.035" length="0.38"/></geometry></collision>
  </link>
  <!-- Wrist pitch. -->
  <joint name="arm_wr0" type="revolute">
    <parent link="arm_link_el1"/>
    <child link="arm_link_wr0"/>
    <origin xyz="0.32 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8326" upper="1.8326" effort="30" velocity="3"/>
  </joint>
  <link name="arm_link_wr0">
    <inertial>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000648" ixy="0" ixz="0" iyy="0.000648" iyz="0" izz="0.000648"/>
    </inertial>
    <!-- wrist pitch housing -->
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
    <visual><origin xyz="0.025 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.04" length="0.05"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0.025 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.04" length="0.05"/></geometry></collision>
  </link>
  <!-- Wrist roll. -->
  <joint name="arm_wr1" type="revolute">
    <parent link="arm_link_wr0"/>
    <child link="arm_link_wr1"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.87979" upper="2.87979" effort="30" velocity="3"/>
  </joint>
  <!-- Gripper palm and fixed lower jaw. Frame: +x out of the gripper, +z towards the moving jaw. -->
  <link name="arm_link_wr1">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000666667" ixy="0" ixz="0" iyy="0.00174" iyz="0" izz="0.00192667"/>
    </inertial>
    <!-- palm -->
    <visual><origin xyz="0.035 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.08 0.06"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.08 0.06"/></geometry></collision>
    <!-- fixed lower jaw, top face at z=-0.02 (2 cm below the roll axis) -->
    <visual><origin xyz="0.105 0 -0.026" rpy="0 0 0"/><geometry><box size="0.09 0.04 0.012"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.105 0 -0.026" rpy="0 0 0"/><geometry><box size="0.09 0.04 0.012"/></geometry></collision>
  </link>
  <!-- Moving upper jaw: 0 closed (jaws touch), -1.57 fully open. -->
  <joint name="arm_f1x" type="revolute">
    <parent link="arm_link_wr1"/>
    <child link="arm_link_fngr"/>
    <origin xyz="0.06 0 -0.014" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="0" effort="15" velocity="3"/>
  </joint>
  <link name="arm_link_fngr">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="2.90667e-05" ixy="0" ixz="0" iyy="0.0001374" iyz="0" izz="0.000161667"/>
    </inertial>
    <!-- upper jaw -->
    <visual><origin xyz="0.045 0 0" rpy="0 0 0"/><geometry><box size="0.09 0.04 0.012"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.045 0 0" rpy="0 0 0"/><geometry><box size="0.09 0.04 0.012"/></geometry></collision>
  </link>
  <!-- Tool frame between the jaws on the roll axis, 2 cm above the lower jaw and 2 cm behind its end: the centre of a 4 cm object held there. +x = approach, jaws close along z. -->
  <joint name="gripper_tip_joint" type="fixed">
    <parent link="arm_link_wr1"/>
    <child link="gripper_tip"/>
    <origin xyz="0.13 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_tip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
  </link>
</robot>

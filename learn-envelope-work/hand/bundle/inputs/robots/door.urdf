<?xml version="1.0"?>
<!-- A hinged door for simulation (the articulated sim_model of spot_erase_board's d1).
     Origin at the hinge; the slab points along +y at hinge = 0 (closed) and along +x
     at hinge = -pi/2 (open), matching the problem's closed and open static models. -->
<robot name="door">
  <link name="frame">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="frame"/>
    <child link="slab"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="0.0" effort="50" velocity="1.5"/>
    <dynamics damping="2.0" friction="0.5"/>
  </joint>
  <link name="slab">
    <inertial>
      <origin xyz="0 0.45 1.0"/>
      <mass value="15"/>
      <inertia ixx="6.0" ixy="0" ixz="0" iyy="5.0" iyz="0" izz="1.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0.45 1.0"/>
      <geometry><box size="0.04 0.9 2.0"/></geometry>
      <material name="wood"><color rgba="0.55 0.35 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0.45 1.0"/>
      <geometry><box size="0.04 0.9 2.0"/></geometry>
    </collision>
  </link>
</robot>

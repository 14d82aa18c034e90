<?xml version="1.0"?>
<!-- A light door that swings the other way from the Spot door: closed is its joint's
     lower limit (0), open is +1.5 rad. Origin at the hinge; the slab along +y when
     closed. tests/world/test_end_stops.py presses it past both stops. -->
<robot name="swing_door">
  <link name="frame">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="frame"/>
    <child link="slab"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.6" effort="30" velocity="1.5"/>
    <dynamics damping="1.0" friction="0.2"/>
  </joint>
  <link name="slab">
    <inertial>
      <origin xyz="0 0.35 1.0"/>
      <mass value="6"/>
      <inertia ixx="2.0" ixy="0" ixz="0" iyy="2.0" iyz="0" izz="0.3"/>
    </inertial>
    <collision>
      <origin xyz="0 0.35 1.0"/>
      <geometry><box size="0.03 0.7 2.0"/></geometry>
    </collision>
  </link>
</robot>

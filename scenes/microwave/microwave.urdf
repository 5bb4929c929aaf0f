<?xml version="1.0"?>
<!--
  A countertop microwave for lfo's kitchen scene. Frame: origin at the bottom of the front face,
  centred across it; x points into the cavity, y to the left seen from the front, z up.
  Outer box 0.36 (x) by 0.36 (y) by 0.30 (z). Cavity, open at the front: x 0 .. 0.34,
  y -0.16 .. 0.16, z 0.02 .. 0.28 (floor top at z = 0.02). The door (0.02 thick) hangs on a
  vertical hinge along the front edge at y = -0.18, x = -0.02, and opens towards -x by turning
  about +z (0 = closed, 1.9 rad at most). Its handle is a vertical bar 0.04 in front of the
  door, 0.32 from the hinge. Collision names are the entity names used in contact states.
-->
<robot name="microwave">
  <link name="microwave">
    <inertial>
      <origin xyz="0.18 0 0.15" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
    <collision name="microwave_floor">
      <origin xyz="0.18 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.36 0.36 0.02"/></geometry>
    </collision>
    <collision name="microwave_roof">
      <origin xyz="0.18 0 0.29" rpy="0 0 0"/>
      <geometry><box size="0.36 0.36 0.02"/></geometry>
    </collision>
    <collision name="microwave_back">
      <origin xyz="0.35 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.02 0.36 0.26"/></geometry>
    </collision>
    <collision name="microwave_wall">
      <origin xyz="0.18 0.17 0.15" rpy="0 0 0"/>
      <geometry><box size="0.36 0.02 0.26"/></geometry>
    </collision>
    <collision name="microwave_wall">
      <origin xyz="0.18 -0.17 0.15" rpy="0 0 0"/>
      <geometry><box size="0.36 0.02 0.26"/></geometry>
    </collision>
  </link>
  <link name="door">
    <inertial>
      <origin xyz="0.01 0.18 0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.026" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.016"/>
    </inertial>
    <collision name="door">
      <origin xyz="0.01 0.18 0.15" rpy="0 0 0"/>
      <geometry><box size="0.02 0.36 0.28"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.04 0.32 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.18"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.02 0.32 0.23" rpy="0 0 0"/>
      <geometry><box size="0.04 0.02 0.02"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.02 0.32 0.07" rpy="0 0 0"/>
      <geometry><box size="0.04 0.02 0.02"/></geometry>
    </collision>
  </link>
  <joint name="door_hinge" type="revolute">
    <parent link="microwave"/>
    <child link="door"/>
    <origin xyz="-0.02 -0.18 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.9" effort="5" velocity="3"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!--
  A kitchen wall cabinet for lfo's cabinet scene, standing on the table. Frame: origin at the
  bottom of the front face, centred across it; x points into the cavity, y to the left seen
  from the front, z up. Outer box 0.34 (x) by 0.44 (y) by 0.38 (z). Cavity, open at the front:
  x 0 .. 0.32, y -0.20 .. 0.20, z 0.03 .. 0.36 (its floor's top at z = 0.03). The door (0.02
  thick, 0.44 wide, 0.37 high, clear of the table by 5 mm) hangs on a vertical hinge along the front edge on the left, at y = 0.22,
  x = -0.02, and opens towards -x by turning about -z (0 = closed, 1.75 rad at most): the
  other hand from the microwave's. Its handle is a vertical bar 0.04 in front of the door,
  0.38 from the hinge. Collision names are the entity names used in contact states.
-->
<robot name="cabinet">
  <link name="cabinet">
    <inertial>
      <origin xyz="0.17 0 0.19" rpy="0 0 0"/>
      <mass value="9"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
    <collision name="cabinet_floor">
      <origin xyz="0.17 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.34 0.44 0.03"/></geometry>
    </collision>
    <collision name="cabinet_roof">
      <origin xyz="0.17 0 0.37" rpy="0 0 0"/>
      <geometry><box size="0.34 0.44 0.02"/></geometry>
    </collision>
    <collision name="cabinet_back">
      <origin xyz="0.33 0 0.195" rpy="0 0 0"/>
      <geometry><box size="0.02 0.44 0.33"/></geometry>
    </collision>
    <collision name="cabinet_wall">
      <origin xyz="0.16 0.21 0.195" rpy="0 0 0"/>
      <geometry><box size="0.32 0.02 0.33"/></geometry>
    </collision>
    <collision name="cabinet_wall">
      <origin xyz="0.16 -0.21 0.195" rpy="0 0 0"/>
      <geometry><box size="0.32 0.02 0.33"/></geometry>
    </collision>
  </link>
  <link name="door">
    <inertial>
      <origin xyz="0.01 -0.22 0.19" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.051" ixy="0" ixz="0" iyy="0.022" iyz="0" izz="0.029"/>
    </inertial>
    <collision name="door">
      <origin xyz="0.01 -0.22 0.19" rpy="0 0 0"/>
      <geometry><box size="0.02 0.44 0.37"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.04 -0.38 0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.18"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.02 -0.38 0.27" rpy="0 0 0"/>
      <geometry><box size="0.04 0.02 0.02"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.02 -0.38 0.11" rpy="0 0 0"/>
      <geometry><box size="0.04 0.02 0.02"/></geometry>
    </collision>
  </link>
  <joint name="door_hinge" type="revolute">
    <parent link="cabinet"/>
    <child link="door"/>
    <origin xyz="-0.02 0.22 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.75" effort="5" velocity="3"/>
  </joint>
</robot>

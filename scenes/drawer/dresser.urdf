<?xml version="1.0"?>
<!--
  A low dresser with one drawer for lfo's drawer scene, standing on the table. Frame: origin at
  the bottom of the front face, centred across it; x points into the body, y to the left seen
  from the front, z up. Outer box 0.30 (x) by 0.40 (y) by 0.20 (z). The drawer is an open tray
  (its frame at the middle of its floor; inner 0.23 by 0.32, walls 0.02 high, its floor's top at z = 0.065) behind a front panel
  0.035 high, low enough for a wrist over it while a gripper sets a cup down inside; it slides out towards -x on a prismatic joint (0 = closed, 0.24 m at most). Its
  handle is a vertical bar 0.05 long, 0.03 in front of the panel, centred across it. The body's roof
  (underside at z = 0.18) leaves room above the tray for a cup when the drawer is shut.
  Collision names are the entity names used in contact states.
-->
<robot name="dresser">
  <link name="dresser">
    <inertial>
      <origin xyz="0.15 0 0.1" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.17" ixy="0" ixz="0" iyy="0.11" iyz="0" izz="0.2"/>
    </inertial>
    <collision name="dresser_base">
      <origin xyz="0.15 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.30 0.40 0.05"/></geometry>
    </collision>
    <collision name="dresser_roof">
      <origin xyz="0.15 0 0.19" rpy="0 0 0"/>
      <geometry><box size="0.30 0.40 0.02"/></geometry>
    </collision>
    <collision name="dresser_back">
      <origin xyz="0.29 0 0.115" rpy="0 0 0"/>
      <geometry><box size="0.02 0.40 0.13"/></geometry>
    </collision>
    <collision name="dresser_wall">
      <origin xyz="0.14 0.19 0.115" rpy="0 0 0"/>
      <geometry><box size="0.28 0.02 0.13"/></geometry>
    </collision>
    <collision name="dresser_wall">
      <origin xyz="0.14 -0.19 0.115" rpy="0 0 0"/>
      <geometry><box size="0.28 0.02 0.13"/></geometry>
    </collision>
  </link>
  <link name="tray">
    <inertial>
      <origin xyz="-0.01 0 0.015" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.009" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.013"/>
    </inertial>
    <collision name="drawer_floor">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.32 0.01"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="-0.13 0 0.0125" rpy="0 0 0"/>
      <geometry><box size="0.02 0.35 0.035"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="0 0.165 0.015" rpy="0 0 0"/>
      <geometry><box size="0.24 0.01 0.02"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="0 -0.165 0.015" rpy="0 0 0"/>
      <geometry><box size="0.24 0.01 0.02"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="0.115 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.01 0.32 0.02"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.17 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.05"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.155 0 0.0345" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.006"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.155 0 -0.0095" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.006"/></geometry>
    </collision>
  </link>
  <joint name="drawer_slide" type="prismatic">
    <parent link="dresser"/>
    <child link="tray"/>
    <origin xyz="0.12 0 0.06" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.24" effort="50" velocity="1"/>
  </joint>
</robot>

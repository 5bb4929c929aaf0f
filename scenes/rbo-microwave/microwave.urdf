<?xml version="1.0"?>
<!--
  The microwave of the RBO dataset's microwave01 video, for lfo's rbo-microwave scene. Frame:
  origin at the bottom of the body's front, centred across it; x points into the cavity, y to
  the left seen from the front, z up. Outer box 0.34 (x) by 0.50 (y) by 0.28 (z). The door
  (0.42 wide, 0.26 tall, 0.02 thick) covers the front's left part and hangs on a vertical
  hinge along its left edge (y = 0.250, x = -0.02); it opens towards -x by turning about -z (0 =
  closed, 1.9 rad at most). The control panel fills the front's right part (y -0.250 to -0.170), flush with the door.
  Proportions read off the video's frames (data/rbo/microwave01.points.toml); the height is
  guessed, and the rest scales with it. The real door has no handle (the person pulls a
  sensing stick fixed near its right edge); the model's is a vertical bar 0.04 in front of the
  door, 0.04 from its free edge, for the robot's grasp. Collision names are the entity names
  used in contact states.
-->
<robot name="microwave">
  <link name="microwave">
    <inertial>
      <origin xyz="0.170 0 0.140" rpy="0 0 0"/>
      <mass value="14"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
    <collision name="microwave_floor">
      <origin xyz="0.170 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.340 0.500 0.02"/></geometry>
    </collision>
    <collision name="microwave_roof">
      <origin xyz="0.170 0 0.270" rpy="0 0 0"/>
      <geometry><box size="0.340 0.500 0.02"/></geometry>
    </collision>
    <collision name="microwave_back">
      <origin xyz="0.330 0 0.140" rpy="0 0 0"/>
      <geometry><box size="0.02 0.500 0.240"/></geometry>
    </collision>
    <collision name="microwave_wall">
      <origin xyz="0.170 0.240 0.140" rpy="0 0 0"/>
      <geometry><box size="0.340 0.02 0.240"/></geometry>
    </collision>
    <collision name="microwave_panel">
      <origin xyz="0.160 -0.210 0.140" rpy="0 0 0"/>
      <geometry><box size="0.360 0.080 0.280"/></geometry>
    </collision>
  </link>
  <link name="door">
    <inertial>
      <origin xyz="0.01 -0.210 0.140" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.026" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.016"/>
    </inertial>
    <collision name="door">
      <origin xyz="0.01 -0.210 0.140" rpy="0 0 0"/>
      <geometry><box size="0.02 0.420 0.260"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.04 -0.380 0.140" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.18"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.02 -0.380 0.220" rpy="0 0 0"/>
      <geometry><box size="0.04 0.02 0.02"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.02 -0.380 0.060" rpy="0 0 0"/>
      <geometry><box size="0.04 0.02 0.02"/></geometry>
    </collision>
  </link>
  <joint name="door_hinge" type="revolute">
    <parent link="microwave"/>
    <child link="door"/>
    <origin xyz="-0.02 0.250 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.9" effort="5" velocity="3"/>
  </joint>
</robot>

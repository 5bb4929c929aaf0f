<?xml version="1.0"?>
<!--
  The drawer cabinet of the RBO dataset's cabinet01 video (R. Martin-Martin, C. Eppner, O. Brock,
  "The RBO Dataset of Articulated Objects and Interactions", 2018, CC BY 4.0), modelled from
  that video: an office pedestal with four drawers. Its proportions are read off frame 0 (the
  front 248 px wide, and from the top the fronts 36.7, 56, 85 and 93 px high at its left edge);
  its size is a guess, 0.42 m wide (a common pedestal), which sets every other length. Frame:
  origin at the bottom of the front face, centred across it; x points into the body, y to the
  left seen from the front, z up. Outer box 0.50 (x) by 0.42 (y) by 0.474 (z).
  Only the top drawer moves (prismatic towards -x, 0 = closed, 0.36 m at most): in the video it
  slides out with the top slab and its knobs. The three lower fronts are part of the body.
  The real handles are horizontal bars; lfo's grasps close the fingers horizontally, so the
  model's top handle is a vertical bar 0.05 long, 0.03 in front of the drawer at the middle
  of the real one. Collision names are the entity names used in contact states.
-->
<robot name="cabinet">
  <link name="cabinet">
    <inertial>
      <origin xyz="0.25 0 0.2" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.6" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="0.7"/>
    </inertial>
    <collision name="cabinet_base">
      <origin xyz="0.25 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.50 0.42 0.02"/></geometry>
    </collision>
    <collision name="cabinet_back">
      <origin xyz="0.49 0 0.237" rpy="0 0 0"/>
      <geometry><box size="0.02 0.42 0.474"/></geometry>
    </collision>
    <collision name="cabinet_wall">
      <origin xyz="0.25 0.2 0.237" rpy="0 0 0"/>
      <geometry><box size="0.48 0.02 0.474"/></geometry>
    </collision>
    <collision name="cabinet_wall">
      <origin xyz="0.25 -0.2 0.237" rpy="0 0 0"/>
      <geometry><box size="0.48 0.02 0.474"/></geometry>
    </collision>
    <!-- The shelf under the top drawer, and the three lower fronts (2 mm gaps between). -->
    <collision name="cabinet_shelf">
      <origin xyz="0.25 0 0.395" rpy="0 0 0"/>
      <geometry><box size="0.48 0.38 0.02"/></geometry>
    </collision>
    <collision name="cabinet_front">
      <origin xyz="-0.01 0 0.3605" rpy="0 0 0"/>
      <geometry><box size="0.02 0.42 0.095"/></geometry>
    </collision>
    <collision name="cabinet_front">
      <origin xyz="-0.01 0 0.2375" rpy="0 0 0"/>
      <geometry><box size="0.02 0.42 0.147"/></geometry>
    </collision>
    <collision name="cabinet_front">
      <origin xyz="-0.01 0 0.081" rpy="0 0 0"/>
      <geometry><box size="0.02 0.42 0.162"/></geometry>
    </collision>
  </link>
  <link name="tray">
    <inertial>
      <origin xyz="-0.0200 0 0.0200" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.06"/>
    </inertial>
    <!-- The front with the top slab: 0.42 wide, 0.064 high, its face at x = -0.02. -->
    <collision name="drawer">
      <origin xyz="-0.2300 0 0.0320" rpy="0 0 0"/>
      <geometry><box size="0.02 0.42 0.064"/></geometry>
    </collision>
    <collision name="drawer_floor">
      <origin xyz="0.0000 0 0.0050" rpy="0 0 0"/>
      <geometry><box size="0.44 0.36 0.01"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="0.0000 0.175 0.0300" rpy="0 0 0"/>
      <geometry><box size="0.44 0.01 0.04"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="0.0000 -0.175 0.0300" rpy="0 0 0"/>
      <geometry><box size="0.44 0.01 0.04"/></geometry>
    </collision>
    <collision name="drawer">
      <origin xyz="0.2150 0 0.0300" rpy="0 0 0"/>
      <geometry><box size="0.01 0.36 0.04"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.2700 0 0.0320" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.05"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.2550 0 0.0540" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.006"/></geometry>
    </collision>
    <collision name="handle">
      <origin xyz="-0.2550 0 0.0100" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.006"/></geometry>
    </collision>
  </link>
  <joint name="drawer_slide" type="prismatic">
    <parent link="cabinet"/>
    <child link="tray"/>
    <origin xyz="0.22 0 0.41" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.36" effort="50" velocity="1"/>
  </joint>
</robot>

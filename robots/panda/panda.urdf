<?xml version="1.0"?>
<!--
  A Franka Emika Panda-like 7-DoF arm with a two-finger parallel gripper, written for lfo.
  Kinematics (joint origins, axes, position limits, effort and velocity limits) follow the
  published Panda data: Franka Emika, "Robot and interface specifications" (FCI documentation,
  frankaemika.github.io/docs/control_parameters.html: Denavit-Hartenberg parameters and joint
  limits) and the joint origins of franka_description (panda_arm.xacro, hand.xacro; Apache-2.0).
  Link masses, centres of mass and the diagonal of the inertia tensors (off-diagonal terms
  dropped) are the identified values of C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano,
  A. De Luca, "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible
  Parameters Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019; the base, hand and finger
  values are plausible estimates. Collision geometry is ours: capsules, cylinders, spheres and
  boxes along each link (no meshes). The finger pads are boxes whose inner faces meet at the
  tool axis when the fingers are closed (finger joint 0) and open to 80 mm (0.04 each).
  panda_tcp is the tool frame: between the finger pads, 0.1034 m from the hand flange, z along
  the approach, y along the finger motion.
-->
<robot name="panda">
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.025566 -2.88e-05 0.057332" rpy="0 0 0"/>
      <mass value="2.92"/>
      <inertia ixx="0.00782" ixy="0" ixz="0" iyy="0.01082" iyz="0" izz="0.01084"/>
    </inertial>
    <collision name="link0">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="0" ixz="0" iyy="0.70661" iyz="0" izz="0.009117"/>
    </inertial>
    <collision name="link1">
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><capsule radius="0.06" length="0.14"/></geometry>
    </collision>
  </link>
  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="0" ixz="0" iyy="0.02811" iyz="0" izz="0.025995"/>
    </inertial>
    <collision name="link2">
      <origin xyz="0 -0.09 0" rpy="1.5707963 0 0"/>
      <geometry><capsule radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="0" ixz="0" iyy="0.036155" iyz="0" izz="0.01083"/>
    </inertial>
    <collision name="link3">
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><capsule radius="0.06" length="0.08"/></geometry>
    </collision>
    <collision name="link3_elbow">
      <origin xyz="0.0825 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0" ixz="0" iyy="0.019552" iyz="0" izz="0.028323"/>
    </inertial>
    <collision name="link4">
      <origin xyz="-0.04 0.07 0" rpy="1.5707963 0 0.3"/>
      <geometry><capsule radius="0.055" length="0.10"/></geometry>
    </collision>
  </link>
  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="0" ixz="0" iyy="0.029474" iyz="0" izz="0.008627"/>
    </inertial>
    <collision name="link5">
      <origin xyz="0 0.02 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.05" length="0.16"/></geometry>
    </collision>
  </link>
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0" ixz="0" iyy="0.004354" iyz="0" izz="0.005433"/>
    </inertial>
    <collision name="link6">
      <origin xyz="0.05 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.045" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="0" ixz="0" iyy="0.010027" iyz="0" izz="0.004815"/>
    </inertial>
    <collision name="link7">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="panda_hand">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0024"/>
    </inertial>
    <collision name="hand">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.06 0.18 0.05"/></geometry>
    </collision>
  </link>
  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0.006 0.027" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <collision name="left_pad">
      <origin xyz="0 0.006 0.027" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.054"/></geometry>
    </collision>
  </link>
  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 -0.006 0.027" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <collision name="right_pad">
      <origin xyz="0 -0.006 0.027" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.054"/></geometry>
    </collision>
  </link>
  <link name="panda_link8"/>
  <link name="panda_tcp"/>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963268 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963268 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963268 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963268 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963268 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981634"/>
  </joint>
  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="panda_finger_joint1" multiplier="1" offset="0"/>
  </joint>
  <joint name="panda_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- UR5 (CB3) for Pomona, written from the DH table in shared/FACTS.md (UR5 section); visual
     meshes from build/bin/pomona_make_robot_meshes (tools/make_robot_meshes.cc):
     link i frame = DH frame i-1 turned by q_i; joint i+1 origin = Tz(d_i) Tx(a_i) Rx(alpha_i).
     Masses, torques and speeds from the same source; joint range +-360 deg, elbow +-180 deg. -->
<robot name="ur5">
  <link name="base_link">
    <inertial><mass value="4.0"/><inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/></inertial>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><cylinder radius="0.075" length="0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/base.obj"/></geometry></visual>
  </link>
  <link name="link1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="3.7"/><inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/></inertial>
    <collision><origin xyz="0 0 0.075" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/link1.obj"/></geometry></visual>
  </link>
  <link name="link2">
    <inertial><origin xyz="-0.2125 0 0.136" rpy="0 0 0"/><mass value="8.393"/><inertia ixx="0.132451" ixy="0" ixz="0" iyy="0.132451" iyz="0" izz="0.012237"/></inertial>
    <collision><origin xyz="-0.2125 0 0.136" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.045" length="0.425"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/link2.obj"/></geometry></visual>
  </link>
  <link name="link3">
    <inertial><origin xyz="-0.196 0 0.0165" rpy="0 0 0"/><mass value="2.33"/><inertia ixx="0.031016" ixy="0" ixz="0" iyy="0.031016" iyz="0" izz="0.00235912"/></inertial>
    <collision><origin xyz="-0.17 0 0.0165" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.038" length="0.34"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/link3.obj"/></geometry></visual>
  </link>
  <link name="link4">
    <inertial><origin xyz="0 0 0.10915" rpy="0 0 0"/><mass value="1.219"/><inertia ixx="0.0019504" ixy="0" ixz="0" iyy="0.0019504" iyz="0" izz="0.0009752"/></inertial>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.09"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/link4.obj"/></geometry></visual>
  </link>
  <link name="link5">
    <inertial><origin xyz="0 0 0.09465" rpy="0 0 0"/><mass value="1.219"/><inertia ixx="0.00171676" ixy="0" ixz="0" iyy="0.00171676" iyz="0" izz="0.0009752"/></inertial>
    <collision><origin xyz="0 0 0.09465" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.11"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/link5.obj"/></geometry></visual>
  </link>
  <link name="link6">
    <inertial><origin xyz="0 0 0.0623" rpy="0 0 0"/><mass value="0.1879"/><inertia ixx="9.11119e-05" ixy="0" ixz="0" iyy="9.11119e-05" iyz="0" izz="0.000132117"/></inertial>
    <collision><origin xyz="0 0 0.0623" rpy="0 0 0"/><geometry><cylinder radius="0.0375" length="0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/link6.obj"/></geometry></visual>
  </link>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/><dynamics damping="0.5" friction="0"/></joint>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/><dynamics damping="0.5" friction="0"/></joint>
  <joint name="joint3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/><dynamics damping="0.5" friction="0"/></joint>
  <joint name="joint4" type="revolute"><parent link="link3"/><child link="link4"/><origin xyz="-0.39225 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/><dynamics damping="0.5" friction="0"/></joint>
  <joint name="joint5" type="revolute"><parent link="link4"/><child link="link5"/><origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/><dynamics damping="0.5" friction="0"/></joint>
  <joint name="joint6" type="revolute"><parent link="link5"/><child link="link6"/><origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/><dynamics damping="0.5" friction="0"/></joint>
  <link name="tool0"/>
  <joint name="flange" type="fixed"><parent link="link6"/><child link="tool0"/><origin xyz="0 0 0.0823" rpy="0 0 0"/></joint>
  <link name="wrist_camera"/>
  <!-- D435 on a bracket above the gripper (the gripper works with tool x pointing down), looking
       along the tool axis; optical frame: z forward, y (image down) along tool x. -->
  <joint name="wrist_camera_mount" type="fixed"><parent link="tool0"/><child link="wrist_camera"/><origin xyz="-0.075 0 0.03" rpy="0 0 -1.5707963267948966"/></joint>
  <!-- Soft gripper: a palm on the flange and three compliant fingers 120 deg apart. Each finger
       is a driven proximal segment (its torque limit sets the grip force) and a distal segment
       on a spring-loaded joint that wraps around the fruit (a fin-ray-like compliance). Pad
       friction and grip force are scenario parameters (gripper.*). Angles: 0 = straight along the
       tool axis, positive = closing towards it. -->
  <link name="gripper_palm">
    <inertial><origin xyz="0 0 0.015" rpy="0 0 0"/><mass value="0.35"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00035"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.03"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.03"/></geometry></visual>
  </link>
  <joint name="gripper_mount" type="fixed"><parent link="tool0"/><child link="gripper_palm"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="finger0_proximal">
    <inertial><origin xyz="0 0 0.025" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="2e-6"/></inertial>
    <collision><origin xyz="-0.004 0 0.025" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.05"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.025" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.05"/></geometry></visual>
  </link>
  <joint name="finger0_proximal_joint" type="revolute"><parent link="gripper_palm"/><child link="finger0_proximal"/><origin xyz="0.040000 0.000000 0.03" rpy="0 0 0.0000000000"/><axis xyz="0 -1 0"/><limit lower="-0.35" upper="1.3" effort="1.0" velocity="3.0"/><dynamics damping="0.02" friction="0"/></joint>
  <link name="finger0_distal">
    <inertial><origin xyz="0 0 0.015" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="-0.004 0 0.015" rpy="0 0 0"/><geometry><box size="0.008 0.018 0.03"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.015" rpy="0 0 0"/><geometry><box size="0.008 0.018 0.03"/></geometry></visual>
  </link>
  <joint name="finger0_distal_joint" type="revolute"><parent link="finger0_proximal"/><child link="finger0_distal"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.3" upper="1.0" effort="0.5" velocity="5.0"/><dynamics damping="0.01" friction="0"/></joint>
  <link name="finger1_proximal">
    <inertial><origin xyz="0 0 0.025" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="2e-6"/></inertial>
    <collision><origin xyz="-0.004 0 0.025" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.05"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.025" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.05"/></geometry></visual>
  </link>
  <joint name="finger1_proximal_joint" type="revolute"><parent link="gripper_palm"/><child link="finger1_proximal"/><origin xyz="-0.020000 0.034641 0.03" rpy="0 0 2.0943951024"/><axis xyz="0 -1 0"/><limit lower="-0.35" upper="1.3" effort="1.0" velocity="3.0"/><dynamics damping="0.02" friction="0"/></joint>
  <link name="finger1_distal">
    <inertial><origin xyz="0 0 0.015" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="-0.004 0 0.015" rpy="0 0 0"/><geometry><box size="0.008 0.018 0.03"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.015" rpy="0 0 0"/><geometry><box size="0.008 0.018 0.03"/></geometry></visual>
  </link>
  <joint name="finger1_distal_joint" type="revolute"><parent link="finger1_proximal"/><child link="finger1_distal"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.3" upper="1.0" effort="0.5" velocity="5.0"/><dynamics damping="0.01" friction="0"/></joint>
  <link name="finger2_proximal">
    <inertial><origin xyz="0 0 0.025" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="2e-6"/></inertial>
    <collision><origin xyz="-0.004 0 0.025" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.05"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.025" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.05"/></geometry></visual>
  </link>
  <joint name="finger2_proximal_joint" type="revolute"><parent link="gripper_palm"/><child link="finger2_proximal"/><origin xyz="-0.020000 -0.034641 0.03" rpy="0 0 4.1887902048"/><axis xyz="0 -1 0"/><limit lower="-0.35" upper="1.3" effort="1.0" velocity="3.0"/><dynamics damping="0.02" friction="0"/></joint>
  <link name="finger2_distal">
    <inertial><origin xyz="0 0 0.015" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="4e-6" ixy="0" ixz="0" iyy="4e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="-0.004 0 0.015" rpy="0 0 0"/><geometry><box size="0.008 0.018 0.03"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.015" rpy="0 0 0"/><geometry><box size="0.008 0.018 0.03"/></geometry></visual>
  </link>
  <joint name="finger2_distal_joint" type="revolute"><parent link="finger2_proximal"/><child link="finger2_distal"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.3" upper="1.0" effort="0.5" velocity="5.0"/><dynamics damping="0.01" friction="0"/></joint>
</robot>

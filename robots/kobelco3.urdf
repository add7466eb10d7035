<?xml version="1.0"?>
<robot name="kobelco3">
  <!-- Sec. V / Table 1 of Tsuji et al.: KOBELCO 3-joint direct-drive planar robot; joint friction as URDF dynamics damping (N m s/rad). -->
  <!-- Planar arm moving in the horizontal plane: joint axes along z (gravity along the axes). -->
  <material name="base"><color rgba="0.25 0.25 0.3 1"/></material>
  <material name="link1"><color rgba="0.2 0.45 0.8 1"/></material>
  <material name="link2"><color rgba="0.3 0.6 0.9 1"/></material>
  <material name="link3"><color rgba="0.2 0.45 0.8 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 -0.03"/><geometry><cylinder radius="0.06" length="0.06"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="2.69" friction="0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.064 0 0"/>
      <mass value="20.8"/>
      <inertia ixx="0.334" ixy="0" ixz="0" iyy="0.334" iyz="0" izz="0.334"/>
    </inertial>
    <visual><origin xyz="0.125 0 0"/><geometry><box size="0.25 0.04 0.02"/></geometry><material name="link1"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="1.88" friction="0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.065 0 0"/>
      <mass value="13.2"/>
      <inertia ixx="0.196" ixy="0" ixz="0" iyy="0.196" iyz="0" izz="0.196"/>
    </inertial>
    <visual><origin xyz="0.125 0 0"/><geometry><box size="0.25 0.04 0.02"/></geometry><material name="link2"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="0.0634" friction="0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.031 0 0"/>
      <mass value="8.84"/>
      <inertia ixx="0.0851" ixy="0" ixz="0" iyy="0.0851" iyz="0" izz="0.0851"/>
    </inertial>
    <visual><origin xyz="0.0625 0 0"/><geometry><box size="0.125 0.03 0.02"/></geometry><material name="link3"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.0225" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="0.125 0 0"/>
  </joint>
  <link name="tip"/>
</robot>

<?xml version="1.0"?>
<robot name="planar4">
  <!-- Sec. IV of Tsuji et al.: 4 links, 0.4 m, 3.75 kg, CoM at mid-link, 0.8 kg m^2 about the CoM, no joint friction given. -->
  <!-- Planar arm moving in the horizontal plane: joint axes along z (gravity along the axes). -->
  <material name="base"><color rgba="0.25 0.25 0.3 1"/></material>
  <material name="link1"><color rgba="0.85 0.45 0.2 1"/></material>
  <material name="link2"><color rgba="0.9 0.6 0.25 1"/></material>
  <material name="link3"><color rgba="0.85 0.45 0.2 1"/></material>
  <material name="link4"><color rgba="0.9 0.6 0.25 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 -0.03"/><geometry><cylinder radius="0.06" length="0.06"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="3.75"/>
      <inertia ixx="0.8" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="0.8"/>
    </inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.04 0.02"/></geometry><material name="link1"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="3.75"/>
      <inertia ixx="0.8" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="0.8"/>
    </inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.04 0.02"/></geometry><material name="link2"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="3.75"/>
      <inertia ixx="0.8" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="0.8"/>
    </inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.04 0.02"/></geometry><material name="link3"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="3.75"/>
      <inertia ixx="0.8" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="0.8"/>
    </inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.04 0.02"/></geometry><material name="link4"/></visual>
    <visual><origin xyz="0 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="base"/></visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="link4"/>
    <child link="tip"/>
    <origin xyz="0.4 0 0"/>
  </joint>
  <link name="tip"/>
</robot>

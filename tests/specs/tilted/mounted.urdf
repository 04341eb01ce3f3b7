<?xml version="1.0"?>
<!-- Two revolute links on a mount reached through a tilted fixed joint; the spec takes the mount
     as its base, so the first joint's origin is expressed relative to a rotated base frame. -->
<robot name="mounted">
  <link name="world"/>
  <joint name="mount_joint" type="fixed">
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/>
    <parent link="world"/>
    <child link="mount"/>
  </joint>
  <link name="mount">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <origin xyz="0 0.05 0.1" rpy="0.2 0.4 -0.3"/>
    <parent link="mount"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.15 0.01 0.02" rpy="0.1 0 0.2"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <origin xyz="0.3 0 0" rpy="0 0.6 0"/>
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.1 0 0.03" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0.002" iyy="0.02" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <parent link="l2"/>
    <child link="tip"/>
  </joint>
  <link name="tip"/>
</robot>

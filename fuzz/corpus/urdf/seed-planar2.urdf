<?xml version="1.0" encoding="utf-8"?>
<!-- The two-link arm of Nam, "Direct Adaptive Control of Nonlinear Robot Dynamics", section 5.
     Both joints turn about z, so the arm moves in the x-y plane; gravity along -y comes from
     robot.toml, not from this file. l1 = l2 = 0.5 m, COMs at mid-link, Izz about each COM.
     Ixx and Iyy do not enter planar motion; they are only chosen to make each inertia valid. -->
<robot name="planar2">
  <link name="base_link"/>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1000" velocity="100"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="50"/>
      <inertia ixx="3" ixy="0" ixz="0" iyy="3" iyz="0" izz="5"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1000" velocity="100"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="30"/>
      <inertia ixx="2" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <!-- The end point z = G(q) of (5.2). -->
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="tip"/>
  </joint>
  <link name="tip"/>
</robot>

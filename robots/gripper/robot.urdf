<?xml version="1.0"?>
<!-- A two-joint arm carrying a parallel gripper whose finger joints are mimic joints of one actuated joint: a mirrored finger, distal phalanges with offsets (one a mimic of a mimic), and a slider the finger joint drives through a multiplier. -->
<robot name="gripper">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.1 0 0.02" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.25 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="30" velocity="2"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0.12 0.01 0" rpy="0 0 0"/><mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0005" iyy="0.01" iyz="0" izz="0.011"/></inertial>
  </link>
  <joint name="wrist_mount" type="fixed">
    <parent link="fore"/><child link="palm"/>
    <origin xyz="0.24 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="palm">
    <inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0004"/></inertial>
  </link>
  <!-- The one actuated finger joint: every other finger joint follows it. -->
  <joint name="finger_left" type="revolute">
    <parent link="palm"/><child link="left_proximal"/>
    <origin xyz="0 0.03 0.06" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="5" velocity="1"/>
  </joint>
  <link name="left_proximal">
    <inertial><origin xyz="0 0 0.025" rpy="0 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="5e-6"/></inertial>
  </link>
  <joint name="finger_right" type="revolute">
    <parent link="palm"/><child link="right_proximal"/>
    <origin xyz="0 -0.03 0.06" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0" effort="5" velocity="1"/>
    <mimic joint="finger_left" multiplier="-1"/>
  </joint>
  <link name="right_proximal">
    <inertial><origin xyz="0 0 0.025" rpy="0 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="5e-6"/></inertial>
  </link>
  <!-- Distal phalanges: a mimic of a mimic, with an offset. -->
  <joint name="tip_right" type="revolute">
    <parent link="right_proximal"/><child link="right_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="1"/>
    <mimic joint="finger_right" multiplier="-1" offset="0.1"/>
  </joint>
  <link name="right_distal">
    <inertial><origin xyz="0 0.003 0.02" rpy="0 0 0"/><mass value="0.04"/>
      <inertia ixx="8e-6" ixy="0" ixz="0" iyy="8e-6" iyz="1e-6" izz="2e-6"/></inertial>
  </link>
  <joint name="tip_left" type="revolute">
    <parent link="left_proximal"/><child link="left_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="1"/>
    <mimic joint="finger_left" multiplier="1" offset="-0.1"/>
  </joint>
  <link name="left_distal">
    <inertial><origin xyz="0 -0.003 0.02" rpy="0 0 0"/><mass value="0.04"/>
      <inertia ixx="8e-6" ixy="0" ixz="0" iyy="8e-6" iyz="-1e-6" izz="2e-6"/></inertial>
  </link>
  <!-- A slider driven by the same finger joint. -->
  <joint name="slider" type="prismatic">
    <parent link="palm"/><child link="pad"/>
    <origin xyz="0 0 0.04" rpy="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="0.02" effort="20" velocity="0.1"/>
    <mimic joint="finger_left" multiplier="0.02" offset="0.005"/>
  </joint>
  <link name="pad">
    <inertial><origin xyz="0 0 0.01" rpy="0 0 0"/><mass value="0.05"/>
      <inertia ixx="5e-6" ixy="0" ixz="0" iyy="5e-6" iyz="0" izz="5e-6"/></inertial>
  </link>
</robot>

<?xml version="1.0"?>
<!-- A gripper finger that mimics the other: one degree of freedom, two moving bodies. -->
<robot name="mimic">
  <link name="base"/>
  <joint name="finger_a" type="prismatic">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="a"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="finger_b" type="prismatic">
    <parent link="base"/>
    <child link="b"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger_a" multiplier="1" offset="0"/>
  </joint>
  <link name="b"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
</robot>

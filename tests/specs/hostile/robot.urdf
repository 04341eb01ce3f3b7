<?xml version="1.0"?>
<!-- Names crafted to break out of string literals, comments and attributes of generated code. -->
<robot name="evil&quot;); panic!(&quot;robot */ {">
  <link name="base &quot;} */ /*"/>
  <link name="arm&quot;); panic!(&quot;link&#10;#[cfg(any())]">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="fore\&quot;{}\n\\">
    <inertial>
      <origin xyz="0.1 0 0.05" rpy="0.1 0.2 0.3"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.005" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="tip r#&quot;raw&quot;# }}"/>
  <joint name="j1&quot;); panic!(&quot;joint */" type="revolute">
    <parent link="base &quot;} */ /*"/>
    <child link="arm&quot;); panic!(&quot;link&#10;#[cfg(any())]"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
    <dynamics damping="0.3" friction="0.1"/>
  </joint>
  <joint name="j2 &apos;\u{0}&apos; //! doc" type="continuous">
    <parent link="arm&quot;); panic!(&quot;link&#10;#[cfg(any())]"/>
    <child link="fore\&quot;{}\n\\"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="tip_joint */ }" type="fixed">
    <parent link="fore\&quot;{}\n\\"/>
    <child link="tip r#&quot;raw&quot;# }}"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>

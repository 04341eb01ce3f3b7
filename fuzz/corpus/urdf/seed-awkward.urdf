<?xml version="1.0" encoding="utf-8"?>
<!-- A test arm that puts the hard cases of URDF import in one tree (7 DoF):
     rotated inertial frames with non-diagonal inertia, joint origins with rpy, unnormalised and
     negative joint axes, a continuous and a prismatic joint, a massless link mid-chain, a massive
     link on a fixed joint mid-chain (merged into its parent body), and a branch whose sibling
     joints sort by name ("a_joint" < "z_joint") opposite to file order. -->
<robot name="awkward">
  <link name="base"/>

  <joint name="yaw" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0.3"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="5"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 -0.02 0.1" rpy="0.3 -0.2 0.5"/>
      <mass value="2.0"/>
      <inertia ixx="0.040017" ixy="-0.003007" ixz="-0.003869" iyy="0.038788" iyz="-0.000865" izz="0.043115"/>
    </inertial>
  </link>

  <!-- Continuous, axis not unit length: must be normalised to (1,1,0)/sqrt(2). -->
  <joint name="tilt" type="continuous">
    <origin xyz="0.05 0 0.3" rpy="1.5707963267948966 0 0.4"/>
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="1 1 0"/>
  </joint>
  <!-- Massless, yet carries the rest of the arm. -->
  <link name="l2"/>

  <joint name="slide" type="prismatic">
    <origin xyz="0 0.1 0" rpy="0 0.2 0"/>
    <parent link="l2"/>
    <child link="l3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.3" effort="200" velocity="1"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.02 0.01 -0.05" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.019940" ixy="0.010393" ixz="-0.010425" iyy="0.036965" iyz="0.005011" izz="0.038037"/>
    </inertial>
  </link>

  <!-- Fixed mid-chain with a massive child: bracket merges into the body of l3. -->
  <joint name="bracket_joint" type="fixed">
    <origin xyz="0 0 0.25" rpy="0.5 0.1 -0.3"/>
    <parent link="l3"/>
    <child link="bracket"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0.03 0 0.02" rpy="-0.4 0.6 0.2"/>
      <mass value="0.8"/>
      <inertia ixx="0.027563" ixy="-0.000388" ixz="0.003881" iyy="0.027433" iyz="0.002407" izz="0.023184"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <origin xyz="0.1 0 0.05" rpy="0 -0.7 0"/>
    <parent link="bracket"/>
    <child link="l4"/>
    <axis xyz="0 2 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="5"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="0.05 0.01 0" rpy="0.1 0.2 0.3"/>
      <mass value="1.2"/>
      <inertia ixx="0.034433" ixy="0.009675" ixz="0.008878" iyy="0.026114" iyz="-0.000048" izz="0.042511"/>
    </inertial>
  </link>

  <!-- Branch at l4: z_joint comes first in the file, a_joint first by name. -->
  <joint name="z_joint" type="revolute">
    <origin xyz="0.2 0.05 0" rpy="0.2 0 0"/>
    <parent link="l4"/>
    <child link="zl1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="30" velocity="5"/>
  </joint>
  <link name="zl1">
    <inertial>
      <origin xyz="0 0.02 0.07" rpy="-0.5 0.3 1.1"/>
      <mass value="0.7"/>
      <inertia ixx="0.012637" ixy="-0.000730" ixz="0.004497" iyy="0.029689" iyz="-0.000810" izz="0.028344"/>
    </inertial>
  </link>
  <joint name="wrist_joint" type="revolute">
    <origin xyz="0 0 0.15" rpy="0 0 1.0"/>
    <parent link="zl1"/>
    <child link="zl2"/>
    <axis xyz="1 -1 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="20" velocity="5"/>
  </joint>
  <link name="zl2">
    <inertial>
      <origin xyz="0.01 0 0.03" rpy="0.7 -0.1 0.4"/>
      <mass value="0.4"/>
      <inertia ixx="0.036209" ixy="0.002393" ixz="-0.005627" iyy="0.037785" iyz="-0.002809" izz="0.035872"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 0.1" rpy="3.141592653589793 0 0"/>
    <parent link="zl2"/>
    <child link="tool"/>
  </joint>
  <link name="tool"/>

  <joint name="a_joint" type="revolute">
    <origin xyz="-0.1 0 0.1" rpy="0 0.5 0"/>
    <parent link="l4"/>
    <child link="al1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="30" velocity="5"/>
  </joint>
  <link name="al1">
    <inertial>
      <origin xyz="0 0 0.08" rpy="0 0 0.6"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/>
    </inertial>
  </link>
</robot>

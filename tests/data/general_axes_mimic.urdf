<?xml version="1.0"?>
<!-- A made-up arm for tests/urdf.rs (written for eomgen, no licence conditions): joint
     axes that are not along x, y or z (a revolute and a prismatic one), a negative axis,
     a mimic joint (multiplier and offset), joint origins with general rpy, inertial
     origins with rpy, full inertia tensors, and a link on a fixed joint. Its reference
     M and h are Pinocchio's (benches/pinocchio_urdf.py, tests/data/general_axes_mimic_pinocchio.json). -->
<robot name="general_axes_mimic">
  <link name="world"/>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="base_fixed" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0.1 -0.05 0.2" rpy="0 0 0.4"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.02 -0.01 0.12" rpy="0.2 -0.1 0.3"/>
      <mass value="2.5"/>
      <inertia ixx="0.031" ixy="0.002" ixz="-0.001" iyy="0.027" iyz="0.0015" izz="0.012"/>
    </inertial>
  </link>
  <joint name="pan" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.15" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0.01 -0.02" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.004" ixy="0.0003" ixz="0.0002" iyy="0.021" iyz="-0.0004" izz="0.02"/>
    </inertial>
  </link>
  <joint name="tilt" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.05 0.1 0.2" rpy="0 1.57079632679 0"/>
    <axis xyz="0.36 0.48 0.8"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.03 0.04" rpy="-0.4 0.25 0.1"/>
      <mass value="0.9"/>
      <inertia ixx="0.0021" ixy="-0.0001" ixz="0.0003" iyy="0.0017" iyz="0.0002" izz="0.0011"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.3 0 0" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <link name="finger">
    <inertial>
      <origin xyz="0.01 0.04 0" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0004" ixy="0.00002" ixz="0" iyy="0.0002" iyz="0.00001" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="link3"/>
    <child link="finger"/>
    <origin xyz="0 0.05 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
    <mimic joint="tilt" multiplier="-0.5" offset="0.2"/>
  </joint>
  <link name="wrist">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0008" ixy="0" ixz="0.00005" iyy="0.0009" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="roll" type="continuous">
    <parent link="link3"/>
    <child link="wrist"/>
    <origin xyz="0.02 0 0.12" rpy="-0.7 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0.3 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0.00001" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="tool_fixed" type="fixed">
    <parent link="wrist"/>
    <child link="tool"/>
    <origin xyz="0 0 0.08" rpy="0 0 1.2"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- A made-up quadruped for eomgen's tests (written for this repository; CC0, no rights reserved):
     a trunk, four legs of hip (about x), thigh and calf (about y), and a massless foot frame on each leg. -->
<robot name="quadruped">
  <link name="trunk">
    <inertial><origin xyz="0.01 -0.005 0.02" rpy="0 0 0"/><mass value="6.0"/>
      <inertia ixx="0.035" ixy="0.001" ixz="-0.002" iyy="0.09" iyz="0.0005" izz="0.11"/></inertial>
  </link>
  <link name="fl_hip"><inertial><origin xyz="0 0.03 0"/><mass value="0.6"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0005"/></inertial></link>
  <link name="fl_thigh"><inertial><origin xyz="0.002 0.01 -0.03" rpy="0.1 0 0"/><mass value="0.9"/><inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.0042" iyz="0.0002" izz="0.0006"/></inertial></link>
  <link name="fl_calf"><inertial><origin xyz="0.005 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.00004"/></inertial></link>
  <link name="fl_foot"/>
  <joint name="fl_hip_joint" type="revolute"><parent link="trunk"/><child link="fl_hip"/><origin xyz="0.19 0.05 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="25" velocity="20"/></joint>
  <joint name="fl_thigh_joint" type="revolute"><parent link="fl_hip"/><child link="fl_thigh"/><origin xyz="0 0.08 0"/><axis xyz="0 1 0"/><limit lower="-1.5707963" upper="3.4907" effort="25" velocity="20"/></joint>
  <joint name="fl_calf_joint" type="revolute"><parent link="fl_thigh"/><child link="fl_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/><limit lower="-2.7" upper="-0.9" effort="35" velocity="15"/></joint>
  <joint name="fl_foot_joint" type="fixed"><parent link="fl_calf"/><child link="fl_foot"/><origin xyz="0 0 -0.2"/></joint>
  <link name="fr_hip"><inertial><origin xyz="0 -0.03 0"/><mass value="0.6"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0005"/></inertial></link>
  <link name="fr_thigh"><inertial><origin xyz="0.002 -0.01 -0.03" rpy="0.1 0 0"/><mass value="0.9"/><inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.0042" iyz="0.0002" izz="0.0006"/></inertial></link>
  <link name="fr_calf"><inertial><origin xyz="0.005 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.00004"/></inertial></link>
  <link name="fr_foot"/>
  <joint name="fr_hip_joint" type="revolute"><parent link="trunk"/><child link="fr_hip"/><origin xyz="0.19 -0.05 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="25" velocity="20"/></joint>
  <joint name="fr_thigh_joint" type="revolute"><parent link="fr_hip"/><child link="fr_thigh"/><origin xyz="0 -0.08 0"/><axis xyz="0 1 0"/><limit lower="-1.5707963" upper="3.4907" effort="25" velocity="20"/></joint>
  <joint name="fr_calf_joint" type="revolute"><parent link="fr_thigh"/><child link="fr_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/><limit lower="-2.7" upper="-0.9" effort="35" velocity="15"/></joint>
  <joint name="fr_foot_joint" type="fixed"><parent link="fr_calf"/><child link="fr_foot"/><origin xyz="0 0 -0.2"/></joint>
  <link name="hl_hip"><inertial><origin xyz="0 0.03 0"/><mass value="0.6"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0005"/></inertial></link>
  <link name="hl_thigh"><inertial><origin xyz="0.002 0.01 -0.03" rpy="0.1 0 0"/><mass value="0.9"/><inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.0042" iyz="0.0002" izz="0.0006"/></inertial></link>
  <link name="hl_calf"><inertial><origin xyz="0.005 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.00004"/></inertial></link>
  <link name="hl_foot"/>
  <joint name="hl_hip_joint" type="revolute"><parent link="trunk"/><child link="hl_hip"/><origin xyz="-0.19 0.05 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="25" velocity="20"/></joint>
  <joint name="hl_thigh_joint" type="revolute"><parent link="hl_hip"/><child link="hl_thigh"/><origin xyz="0 0.08 0"/><axis xyz="0 1 0"/><limit lower="-1.5707963" upper="3.4907" effort="25" velocity="20"/></joint>
  <joint name="hl_calf_joint" type="revolute"><parent link="hl_thigh"/><child link="hl_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/><limit lower="-2.7" upper="-0.9" effort="35" velocity="15"/></joint>
  <joint name="hl_foot_joint" type="fixed"><parent link="hl_calf"/><child link="hl_foot"/><origin xyz="0 0 -0.2"/></joint>
  <link name="hr_hip"><inertial><origin xyz="0 -0.03 0"/><mass value="0.6"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0005"/></inertial></link>
  <link name="hr_thigh"><inertial><origin xyz="0.002 -0.01 -0.03" rpy="0.1 0 0"/><mass value="0.9"/><inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.0042" iyz="0.0002" izz="0.0006"/></inertial></link>
  <link name="hr_calf"><inertial><origin xyz="0.005 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.00004"/></inertial></link>
  <link name="hr_foot"/>
  <joint name="hr_hip_joint" type="revolute"><parent link="trunk"/><child link="hr_hip"/><origin xyz="-0.19 -0.05 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="25" velocity="20"/></joint>
  <joint name="hr_thigh_joint" type="revolute"><parent link="hr_hip"/><child link="hr_thigh"/><origin xyz="0 -0.08 0"/><axis xyz="0 1 0"/><limit lower="-1.5707963" upper="3.4907" effort="25" velocity="20"/></joint>
  <joint name="hr_calf_joint" type="revolute"><parent link="hr_thigh"/><child link="hr_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/><limit lower="-2.7" upper="-0.9" effort="35" velocity="15"/></joint>
  <joint name="hr_foot_joint" type="fixed"><parent link="hr_calf"/><child link="hr_foot"/><origin xyz="0 0 -0.2"/></joint>
</robot>

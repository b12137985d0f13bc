<?xml version="1.0"?>
<!--
  The five-link planar biped of Fujimoto (2007), Table 1: 1.2 m tall, 60 kg.
  Choices where the reference gives only masses and lengths (see docs/models.md):
  - every link is a uniform slender rod: centre of mass at its middle, pitch inertia
    iyy = m L^2 / 12 about the centre. ixx equals iyy and izz is that of a 2 cm radius rod
    (m r^2 / 2); neither affects motion in the x-z plane, they only keep the tensor positive
    definite.
  - the torso's origin is at the hips, its centre of mass 0.3 m above; both hips sit at that
    origin; thigh and shin hang along -z from their joint, 0.3 m each; the feet are points at
    the shin ends (contacts left_foot and right_foot, 0 0 -0.3 on each shin).
  - joint angles are about +y; a positive hip angle swings the thigh backward, a positive
    knee angle folds the shin backward (flexion). Limits are generous bounds for validity
    reports, not from the reference.
-->
<robot name="five_link_runner">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="0.6" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.004"/>
    </inertial>
  </link>

  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.075" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="left_shin">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.075" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.075" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="right_shin">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.075" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.002"/>
    </inertial>
  </link>

  <joint name="base_x" type="revolute">
    <parent link="torso"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="150" velocity="20"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shin"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.5" effort="150" velocity="20"/>
  </joint>
  <joint name="right_hip" type="revolute">
    <parent link="torso"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="150" velocity="20"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shin"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.5" effort="150" velocity="20"/>
  </joint>
</robot>

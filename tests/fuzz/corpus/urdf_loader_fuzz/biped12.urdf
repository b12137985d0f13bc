<?xml version="1.0"?>
<!--
  biped12: a 3D biped of the five-link runner's size (1.2 m, 60 kg) with 12 actuated joints,
  to prove the dynamics core general (see docs/models.md).
  - pelvis is the base link; the torso is fixed to it (merged into the pelvis body).
  - per leg: hip_yaw (z), hip_roll (x), hip_pitch (y), knee (y), ankle_pitch (y), ankle_roll (x);
    thigh and shin 0.3 m; the foot's sole point 0.05 m below the ankle (contacts left_foot,
    right_foot at 0 0 -0.05 on each foot link).
  - the right leg is the mirror image of the left through the x-z plane: its yaw and roll
    axes point the other way and its inertia products ixy, iyz change sign, so the left/right
    mirror map is a pure swap of joint names (left_hip_roll <-> right_hip_roll, ...).
  - inertias are those of boxes and cylinders of the links' sizes, some with rotated inertial
    frames and products of inertia, so the full rotated tensor is exercised.
-->
<robot name="biped12">
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.09" ixy="0.0" ixz="0.002" iyy="0.05" iyz="0.0" izz="0.11"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.01 0 0.22" rpy="0 0.1 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.42" ixy="0.0" ixz="0.01" iyy="0.36" iyz="0.0" izz="0.12"/>
    </inertial>
  </link>
  <joint name="torso_fixed" type="fixed">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="left_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0015" ixy="0.0" ixz="0.0" iyy="0.0015" iyz="0.0" izz="0.001"/>
    </inertial>
  </link>
  <link name="left_hip_roll_link">
    <inertial>
      <origin xyz="0 0.01 -0.02" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0.0" iyy="0.0012" iyz="0.0002" izz="0.001"/>
    </inertial>
  </link>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0.005 0.005 -0.14" rpy="0.05 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.065" ixy="0.0005" ixz="0.002" iyy="0.062" iyz="0.001" izz="0.012"/>
    </inertial>
  </link>
  <link name="left_shin">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.048" ixy="0.0" ixz="0.001" iyy="0.047" iyz="0.0" izz="0.008"/>
    </inertial>
  </link>
  <link name="left_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0.0" ixz="0.0" iyy="0.0004" iyz="0.0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="left_foot">
    <inertial>
      <origin xyz="0.03 0 -0.03" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" ixy="0.0" ixz="0.0004" iyy="0.006" iyz="0.0" izz="0.007"/>
    </inertial>
  </link>
  <joint name="left_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="left_hip_yaw_link"/>
    <origin xyz="0 0.1 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="60" velocity="15"/>
  </joint>
  <joint name="left_hip_roll" type="revolute">
    <parent link="left_hip_yaw_link"/>
    <child link="left_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.8" effort="120" velocity="15"/>
  </joint>
  <joint name="left_hip_pitch" type="revolute">
    <parent link="left_hip_roll_link"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="150" velocity="20"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shin"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.5" effort="200" velocity="20"/>
  </joint>
  <joint name="left_ankle_pitch" type="revolute">
    <parent link="left_shin"/>
    <child link="left_ankle_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="100" velocity="20"/>
  </joint>
  <joint name="left_ankle_roll" type="revolute">
    <parent link="left_ankle_link"/>
    <child link="left_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="60" velocity="20"/>
  </joint>
  <link name="right_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0015" ixy="-0.0" ixz="0.0" iyy="0.0015" iyz="-0.0" izz="0.001"/>
    </inertial>
  </link>
  <link name="right_hip_roll_link">
    <inertial>
      <origin xyz="0 -0.01 -0.02" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="-0.0001" ixz="0.0" iyy="0.0012" iyz="-0.0002" izz="0.001"/>
    </inertial>
  </link>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0.005 -0.005 -0.14" rpy="-0.05 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.065" ixy="-0.0005" ixz="0.002" iyy="0.062" iyz="-0.001" izz="0.012"/>
    </inertial>
  </link>
  <link name="right_shin">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.048" ixy="-0.0" ixz="0.001" iyy="0.047" iyz="-0.0" izz="0.008"/>
    </inertial>
  </link>
  <link name="right_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="-0.0" ixz="0.0" iyy="0.0004" iyz="-0.0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="right_foot">
    <inertial>
      <origin xyz="0.03 0 -0.03" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" ixy="-0.0" ixz="0.0004" iyy="0.006" iyz="-0.0" izz="0.007"/>
    </inertial>
  </link>
  <joint name="right_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="right_hip_yaw_link"/>
    <origin xyz="0 -0.1 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.6" upper="0.6" effort="60" velocity="15"/>
  </joint>
  <joint name="right_hip_roll" type="revolute">
    <parent link="right_hip_yaw_link"/>
    <child link="right_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.8" effort="120" velocity="15"/>
  </joint>
  <joint name="right_hip_pitch" type="revolute">
    <parent link="right_hip_roll_link"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="150" velocity="20"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shin"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.5" effort="200" velocity="20"/>
  </joint>
  <joint name="right_ankle_pitch" type="revolute">
    <parent link="right_shin"/>
    <child link="right_ankle_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="100" velocity="20"/>
  </joint>
  <joint name="right_ankle_roll" type="revolute">
    <parent link="right_ankle_link"/>
    <child link="right_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="60" velocity="20"/>
  </joint>
</robot>

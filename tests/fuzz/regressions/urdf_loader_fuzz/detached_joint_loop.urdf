<?xml version="1.0"?>
<!-- A root link and two links whose joints make a loop of their own: urdfdom rejects it and
     leaks the loop's links (their shared pointers hold each other); the loader rejects it
     first. -->
<robot name="loop">
  <link name="torso"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="thigh"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="shin"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="knee" type="continuous"><parent link="thigh"/><child link="shin"/><axis xyz="0 1 0"/></joint>
  <joint name="back" type="continuous"><parent link="shin"/><child link="thigh"/><axis xyz="0 1 0"/></joint>
</robot>

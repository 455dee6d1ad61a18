<?xml version="1.0"?>
<robot name="fuzz">
  <link name="pelvis"><collision><geometry><box size="0.2 0.3 0.15"/></geometry></collision></link>
  <joint name="waist" type="revolute"><parent link="pelvis"/><child link="chest"/>
    <origin xyz="0 0 0.15"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" velocity="1" effort="1"/></joint>
  <link name="chest"><collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.12" length="0.25"/></geometry></collision></link>
  <joint name="camera_mount" type="fixed"><parent link="chest"/><child link="camera_link"/><origin xyz="0.12 0 0.25"/></joint>
  <link name="camera_link"/>
  <joint name="slide" type="prismatic"><parent link="pelvis"/><child link="tray"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" velocity="0.1" effort="1"/></joint>
  <link name="tray"><collision><geometry><box size="0.05 0.05 0.01"/></geometry></collision></link>
  <joint name="r_shoulder" type="revolute"><parent link="chest"/><child link="r_upper"/>
    <origin xyz="0 -0.2 0.25"/><axis xyz="0 1 0"/><limit lower="-3" upper="1" velocity="100" effort="1"/></joint>
  <link name="r_upper"><collision><origin xyz="0 0 -0.12"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>
  <joint name="r_elbow" type="revolute"><parent link="r_upper"/><child link="r_fore"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" velocity="3" effort="1"/></joint>
  <link name="r_fore"><collision><geometry><mesh filename="meshes/forearm.obj" scale="1 1 1"/></geometry></collision></link>
  <joint name="r_wrist" type="continuous"><parent link="r_fore"/><child link="r_hand"/>
    <origin xyz="0 0 -0.22"/><axis xyz="0 0 1"/></joint>
  <link name="r_hand"><collision><origin xyz="0 0 -0.05"/><geometry><sphere radius="0.04"/></geometry></collision></link>
  <joint name="l_shoulder" type="revolute"><parent link="chest"/><child link="l_upper"/>
    <origin xyz="0 0.2 0.25"/><axis xyz="0 1 0"/><limit lower="-3" upper="1" velocity="100" effort="1"/></joint>
  <link name="l_upper"><collision><origin xyz="0 0 -0.12"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>
  <joint name="l_elbow" type="revolute"><parent link="l_upper"/><child link="l_fore"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" velocity="3" effort="1"/></joint>
  <link name="l_fore"><collision><geometry><mesh filename="meshes/forearm.obj" scale="1 1 1"/></geometry></collision></link>
  <joint name="l_wrist" type="continuous"><parent link="l_fore"/><child link="l_hand"/>
    <origin xyz="0 0 -0.22"/><axis xyz="0 0 1"/></joint>
  <link name="l_hand"><collision><origin xyz="0 0 -0.05"/><geometry><sphere radius="0.04"/></geometry></collision></link>
</robot>

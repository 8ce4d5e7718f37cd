<?xml version="1.0"?>
<!--
  The planar 4R arm of ftw's planar4r preset (4 x 0.35 m, physical limits +-150 deg, nominal
  0, 30, 30, 30 deg), written the way URDF files usually are rather than the way ftw counts:
  the plane of motion is tilted by the mount, link 2 is built with a 30 deg bend, joint 3's
  axis points the other way (-z), joint 4's frame is turned by -45 deg, and the joints and the
  tip sit up to 0.05 m off the plane.  In its own joint coordinates, planar4r's limits and
  nominal posture are:
    j1 [-150, 150], j2 [-180, 120], j3 [-150, 150], j4 [-105, 195]; nominal 0 0 -30 75
  so that ftw area with this URDF and nominal 0 0 -30 75 is the planar4r preset.
-->
<robot name="planar4r_urdf">
  <link name="world"/>
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="tip"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.35 0 0.02" rpy="0 0 0.5235987755982988"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="2.0943951023931953" effort="10" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="1"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.35 0 -0.01" rpy="0 0 -0.7853981633974483"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8325957145940461" upper="3.4033920413889427" effort="10" velocity="1"/>
  </joint>
  <joint name="tool" type="fixed">
    <parent link="link4"/>
    <child link="tip"/>
    <origin xyz="0.35 0 0.05" rpy="0 0 0"/>
  </joint>
</robot>

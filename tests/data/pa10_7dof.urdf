<?xml version="1.0"?>
<!--
  A 7-joint PA-10-like arm, written from the numbers of Naik et al., "An Example of Computing
  the Failure-Tolerant Workspace Area for a Planar Kinematically Redundant Robot", Sec. II, only:
  0.45 m from S2 to E1, 0.50 m from E1 to W1, and 0.45 m from W1 to the tool point (the last link
  with its tool offset); limits +-94, +-143, +-150 deg on S2, E1, W1 (joints 2, 4, 6; W1's range
  cut for the tool as in the paper).  The other joints' positions and limits (S1, S3, E2, W2,
  the 0.317 m base height, the 0.08 m flange) are illustrative, not the manufacturer's.
  Locking S1, S3, E2 and W2 at 0 leaves the paper's planar 3R arm (ftw's pa10 preset):
    ftw area (urdf tests/data/pa10_7dof.urdf, lock S1=0 S3=0 E2=0 W2=0, tip tool,
             nominal 0 90 90, dtheta 24.4 45.1 40.9, method exact)
-->
<robot name="pa10_7dof">
  <link name="base_link"/>
  <link name="shoulder_base"/>
  <link name="upper_arm"/>
  <link name="upper_arm_roll"/>
  <link name="forearm"/>
  <link name="forearm_roll"/>
  <link name="wrist"/>
  <link name="flange"/>
  <link name="tool"/>
  <joint name="S1" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_base"/>
    <origin xyz="0 0 0.317" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0892327760299634" upper="3.0892327760299634" effort="100" velocity="1"/>
  </joint>
  <joint name="S2" type="revolute">
    <parent link="shoulder_base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6406094968746698" upper="1.6406094968746698" effort="100" velocity="1"/>
  </joint>
  <joint name="S3" type="revolute">
    <parent link="upper_arm"/>
    <child link="upper_arm_roll"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.036872898470133" upper="3.036872898470133" effort="100" velocity="1"/>
  </joint>
  <joint name="E1" type="revolute">
    <parent link="upper_arm_roll"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4958208303518914" upper="2.4958208303518914" effort="100" velocity="1"/>
  </joint>
  <joint name="E2" type="revolute">
    <parent link="forearm"/>
    <child link="forearm_roll"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.4505895925855405" upper="4.4505895925855405" effort="100" velocity="1"/>
  </joint>
  <joint name="W1" type="revolute">
    <parent link="forearm_roll"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="100" velocity="1"/>
  </joint>
  <joint name="W2" type="revolute">
    <parent link="wrist"/>
    <child link="flange"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" effort="100" velocity="1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0.37" rpy="0 0 0"/>
  </joint>
</robot>

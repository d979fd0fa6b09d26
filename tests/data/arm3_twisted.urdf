<?xml version="1.0"?>
<!-- A small arm written for the tests (tests/test_urdf.py): a yaw base about z, its plane 0.25 to the side of the
     yaw axis, three parallel joints about y (the elbow's axis reversed, the wrist's origin moved along its own
     axis), a tip bent 0.3 rad from the wrist's link, a shoulder lifted 0.4 above the base. -->
<robot name="arm3_twisted">
  <link name="base_link"/>
  <link name="turret"/>
  <link name="upper"/>
  <link name="fore"/>
  <link name="hand"/>
  <link name="tool"/>
  <joint name="yaw" type="continuous">
    <parent link="base_link"/><child link="turret"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper"/>
    <origin xyz="0 0.25 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="1.0" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.9 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.8" upper="2.8" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.8 0.05 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="hand"/><child link="tool"/>
    <origin xyz="0.4 0 0.1" rpy="0 0.3 0"/>
  </joint>
</robot>

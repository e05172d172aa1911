<?xml version="1.0"?>
<!-- A 6-DOF arm written the way manufacturers' URDFs are (UR e-series geometry): base and
     flange frames, fixed joints, visual/collision meshes by package:// URIs that do not resolve
     here, inertials. For tests of loading a real-form URDF without meshes. -->
<robot name="ur_style_arm">
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="base_link"/>
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/><child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <link name="base_link_inertia">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/base.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://ur_description/meshes/ur5e/collision/base.stl"/></geometry></collision>
    <inertial><mass value="4.0"/><origin xyz="0 0 0"/><inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/></inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <link name="shoulder_link">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/shoulder.dae"/></geometry></visual>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <link name="upper_arm_link">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/upperarm.dae"/></geometry></visual>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.14"/>
  </joint>
  <link name="forearm_link">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/forearm.dae"/></geometry></visual>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="6.28"/>
  </joint>
  <link name="wrist_1_link">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/wrist1.dae"/></geometry></visual>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 -2.044e-11" rpy="1.570796327 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="6.28"/>
  </joint>
  <link name="wrist_2_link">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/wrist2.dae"/></geometry></visual>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0.0996 -2.043e-11" rpy="1.570796326589793 3.141592653589793 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="6.28"/>
  </joint>
  <link name="wrist_3_link">
    <visual><geometry><mesh filename="package://ur_description/meshes/ur5e/visual/wrist3.dae"/></geometry></visual>
  </link>
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>
  <link name="flange"/>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/><child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>
  <link name="tool0"/>
</robot>

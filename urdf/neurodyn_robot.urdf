<?xml version="1.0"?>
<!-- The simulated assistant robot: a stationary base at the table's edge, a pan-tilt camera
     head on a mast above the table, and a 7-joint arm with a gripper frame. The root is base_link, on
     the floor plane of the table's top (z up, x towards the table). Where it stands in the table's
     `workspace` frame is not in this file: tf gets workspace -> base_link from the calibration
     (launch/calibration.launch, config/calibration.yaml), and the simulation keeps its own ground
     truth (the scenario's `robot:`, default x = -0.45 m). Limits: position [rad], velocity [rad/s].
     The synthetic camera renders from camera_optical_frame (z forward, x right, y down). -->
<robot name="neurodyn_robot">
  <material name="grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>

  <link name="base_link">
    <visual><origin xyz="-0.05 0 -0.375"/><geometry><box size="0.3 0.4 0.75"/></geometry><material name="grey"/></visual>
  </link>

  <!-- Head: a mast leaning over the table's near edge, pan about z, tilt about y (positive: down). -->
  <link name="head_mount">
    <visual><origin xyz="-0.1 0 -0.4"/><geometry><cylinder radius="0.03" length="0.8"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/><child link="head_mount"/><origin xyz="0.20 0 0.80"/>
  </joint>
  <link name="head_pan_link">
    <visual><origin xyz="0 0 0.025"/><geometry><cylinder radius="0.05" length="0.05"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="head_pan_joint" type="revolute">
    <parent link="head_mount"/><child link="head_pan_link"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" velocity="1.5" effort="10"/>
  </joint>
  <link name="head_tilt_link">
    <visual><origin xyz="0.03 0 0.03"/><geometry><box size="0.1 0.16 0.06"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/><child link="head_tilt_link"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="1.5" velocity="1.5" effort="10"/>
  </joint>
  <link name="camera_link">
    <visual><origin xyz="-0.01 0 0"/><geometry><box size="0.03 0.12 0.03"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="head_tilt_link"/><child link="camera_link"/><origin xyz="0.06 0 0.04"/>
  </joint>
  <link name="camera_optical_frame"/>
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_optical_frame"/><origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <!-- Arm: seven revolute joints alternating z and y axes (as a KUKA LWR), shoulder right of the head. -->
  <link name="arm_base">
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.06" length="0.1"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/><child link="arm_base"/><origin xyz="0.05 -0.30 0.10"/>
  </joint>
  <link name="arm_link_1"><visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.05" length="0.1"/></geometry><material name="orange"/></visual></link>
  <link name="arm_link_2"><visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.045" length="0.3"/></geometry><material name="orange"/></visual></link>
  <link name="arm_link_3"><visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.045" length="0.1"/></geometry><material name="orange"/></visual></link>
  <link name="arm_link_4"><visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry><material name="orange"/></visual></link>
  <link name="arm_link_5"><visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.04" length="0.1"/></geometry><material name="orange"/></visual></link>
  <link name="arm_link_6"><visual><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.035" length="0.06"/></geometry><material name="dark"/></visual></link>
  <link name="arm_link_7"><visual><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.03" length="0.06"/></geometry><material name="dark"/></visual></link>
  <joint name="arm_joint_1" type="revolute">
    <parent link="arm_base"/><child link="arm_link_1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="1.0" effort="100"/>
  </joint>
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_link_1"/><child link="arm_link_2"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="1.0" effort="100"/>
  </joint>
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_link_2"/><child link="arm_link_3"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="1.2" effort="60"/>
  </joint>
  <joint name="arm_joint_4" type="revolute">
    <parent link="arm_link_3"/><child link="arm_link_4"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="1.2" effort="60"/>
  </joint>
  <joint name="arm_joint_5" type="revolute">
    <parent link="arm_link_4"/><child link="arm_link_5"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="1.8" effort="30"/>
  </joint>
  <joint name="arm_joint_6" type="revolute">
    <parent link="arm_link_5"/><child link="arm_link_6"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="30"/>
  </joint>
  <joint name="arm_joint_7" type="revolute">
    <parent link="arm_link_6"/><child link="arm_link_7"/><origin xyz="0 0 0.06"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="10"/>
  </joint>
  <link name="gripper_frame">
    <visual><origin xyz="0 0 -0.02"/><geometry><box size="0.04 0.1 0.04"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="gripper_joint" type="fixed">
    <parent link="arm_link_7"/><child link="gripper_frame"/><origin xyz="0 0 0.10"/>
  </joint>
</robot>

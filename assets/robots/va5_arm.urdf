<?xml version="1.0"?>
<!-- virtuesim VA-5: a 5-DOF table-top arm (pan, shoulder, elbow, wrist pitch, wrist roll) with a
     two-finger parallel gripper. Primitive geometry only; metres, radians, +Z up.
     At all-zero joint angles the arm points straight up; the tool frame's +Z points along the
     last link, so a top-down grasp has the tool's +Z pointing down (world -Z). -->
<robot name="va5_arm">
  <material name="arm_grey"><color rgba="0.78 0.80 0.84 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="arm_dark"><color rgba="0.18 0.19 0.22 1"/></material>

  <link name="base_link">
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.10" length="0.10"/></geometry><material name="arm_dark"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.10" length="0.10"/></geometry></collision>
  </link>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.10"/><axis xyz="0 0 1"/>
    <limit lower="-2.97" upper="2.97" velocity="1.6" effort="50"/>
  </joint>
  <link name="shoulder_link">
    <visual><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.075" length="0.12"/></geometry><material name="arm_orange"/></visual>
    <collision><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.075" length="0.12"/></geometry></collision>
  </link>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm"/>
    <origin xyz="0 0 0.12"/><axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" velocity="1.4" effort="50"/>
  </joint>
  <link name="upper_arm">
    <visual><origin xyz="0 0 0.25"/><geometry><box size="0.075 0.075 0.50"/></geometry><material name="arm_grey"/></visual>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.075 0.075 0.50"/></geometry></collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 0 0.50"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="1.8" effort="30"/>
  </joint>
  <link name="forearm">
    <visual><origin xyz="0 0 0.225"/><geometry><box size="0.06 0.06 0.45"/></geometry><material name="arm_grey"/></visual>
    <collision><origin xyz="0 0 0.225"/><geometry><box size="0.06 0.06 0.45"/></geometry></collision>
  </link>
  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm"/><child link="wrist"/>
    <origin xyz="0 0 0.45"/><axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="2.2" velocity="2.2" effort="10"/>
  </joint>
  <link name="wrist">
    <visual><origin xyz="0 0 0.04"/><geometry><box size="0.055 0.055 0.08"/></geometry><material name="arm_orange"/></visual>
    <collision><origin xyz="0 0 0.04"/><geometry><box size="0.055 0.055 0.08"/></geometry></collision>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist"/><child link="hand"/>
    <origin xyz="0 0 0.08"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" velocity="3.0" effort="5"/>
  </joint>
  <link name="hand">
    <visual><origin xyz="0 0 0.015"/><geometry><box size="0.04 0.12 0.03"/></geometry><material name="arm_dark"/></visual>
    <collision><origin xyz="0 0 0.015"/><geometry><box size="0.04 0.12 0.03"/></geometry></collision>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="hand"/><child link="finger_left"/>
    <origin xyz="0 0.0 0.03"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.05" velocity="0.1" effort="20"/>
  </joint>
  <link name="finger_left">
    <visual><origin xyz="0 0.0075 0.035"/><geometry><box size="0.025 0.015 0.07"/></geometry><material name="arm_dark"/></visual>
    <collision><origin xyz="0 0.0075 0.035"/><geometry><box size="0.025 0.015 0.07"/></geometry></collision>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="hand"/><child link="finger_right"/>
    <origin xyz="0 0.0 0.03"/><axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.05" velocity="0.1" effort="20"/>
  </joint>
  <link name="finger_right">
    <visual><origin xyz="0 -0.0075 0.035"/><geometry><box size="0.025 0.015 0.07"/></geometry><material name="arm_dark"/></visual>
    <collision><origin xyz="0 -0.0075 0.035"/><geometry><box size="0.025 0.015 0.07"/></geometry></collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="hand"/><child link="tool_centre"/>
    <origin xyz="0 0 0.085"/>
  </joint>
  <link name="tool_centre"/>
</robot>

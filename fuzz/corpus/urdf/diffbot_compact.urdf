<?xml version="1.0"?>
<robot name="diffbot">
  <material name="deck_blue"><color rgba="0.15 0.35 0.75 1.0"/></material>
  <material name="tyre_black"><color rgba="0.08 0.08 0.08 1.0"/></material>
  <material name="caster_grey"><color rgba="0.6 0.6 0.6 1.0"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="-0.10 0 0.02" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.045417" ixy="0" ixz="0" iyy="0.034667" iyz="0" izz="0.077417"/>
    </inertial>
    <visual>
      <origin xyz="-0.10 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.40 0.46 0.08"/></geometry>
      <material name="deck_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.10 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.40 0.46 0.08"/></geometry>
    </collision>
  </link>
  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.20"/>
      <inertia ixx="0.000195" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.000195"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.03"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.03"/></geometry>
    </collision>
  </link>
  <link name="right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.20"/>
      <inertia ixx="0.000195" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.000195"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.03"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.03"/></geometry>
    </collision>
  </link>
  <link name="caster">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-6" ixy="0" ixz="0" iyy="8e-6" iyz="0" izz="8e-6"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="caster_grey"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.275 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5" velocity="30"/>
  </joint>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.275 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5" velocity="30"/>
  </joint>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.28 0 -0.04" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!--
  skidbot: a four-wheel skid steer the size of a Clearpath Jackal, written for trackbench in the
  shape published skid-steer descriptions have (no file copied):
    base_link       the root, massless (REP-120), at the wheels' centre height;
    chassis_link    the body, on a fixed joint (lumped into base_link at load, as Gazebo does);
    imu_link        massless, on a fixed joint;
    four wheels     on continuous joints from chassis_link about +y, two a side.

  Chosen as plausible for a 16 kg outdoor research robot: wheel radius 0.098 m, the wheels at
  x = +-0.131 m (wheelbase 0.262 m) and y = +-0.1875 m (0.375 m between the sides), 0.04 m wide.
  Chassis 14 kg, a box 0.42 x 0.31 x 0.14 m centred 0.03 m above the axles; wheels 0.5 kg each.
  Inertias are those of the solid shapes:
    box  14 kg, (0.42, 0.31, 0.14): Ixx = m (b^2 + c^2) / 12 = 0.134983, Iyy = m (a^2 + c^2) / 12 = 0.228667,
                                    Izz = m (a^2 + b^2) / 12 = 0.317917
    disc 0.5 kg, r 0.098, h 0.04 (axis y): Iyy = m r^2 / 2 = 0.002401,
                                    Ixx = Izz = m (3 r^2 + h^2) / 12 = 0.00126717
  Wheel joints: <limit effort="20" velocity="20"/> (a Jackal-class drive: 2 m/s at r = 0.098 m),
  which trackbench takes for motor.max_torque_Nm and control.max_wheel_speed_radps.

  A skid steer turns by skidding its wheels sideways, so it turns slower than the distance between
  its sides says: its effective track (robot.effective_track_m) is measured with
  scenarios/skid_steer/measure_track.yaml (docs/physics.md, "Skid steer").
-->
<robot name="skidbot">
  <material name="body_yellow"><color rgba="0.95 0.75 0.1 1.0"/></material>
  <material name="tyre_black"><color rgba="0.08 0.08 0.08 1.0"/></material>

  <link name="base_link"/>

  <joint name="chassis_joint" type="fixed">
    <parent link="base_link"/>
    <child link="chassis_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="chassis_link">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.134983" ixy="0" ixz="0" iyy="0.228667" iyz="0" izz="0.317917"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.42 0.31 0.14"/></geometry>
      <material name="body_yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.42 0.31 0.14"/></geometry>
    </collision>
  </link>

  <joint name="imu_joint" type="fixed">
    <parent link="chassis_link"/>
    <child link="imu_link"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="imu_link"/>

  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="chassis_link"/>
    <child link="front_left_wheel_link"/>
    <origin xyz="0.131 0.1875 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="20"/>
  </joint>
  <link name="front_left_wheel_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.00126717" ixy="0" ixz="0" iyy="0.002401" iyz="0" izz="0.00126717"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
    </collision>
  </link>

  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="chassis_link"/>
    <child link="front_right_wheel_link"/>
    <origin xyz="0.131 -0.1875 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="20"/>
  </joint>
  <link name="front_right_wheel_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.00126717" ixy="0" ixz="0" iyy="0.002401" iyz="0" izz="0.00126717"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
    </collision>
  </link>

  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="chassis_link"/>
    <child link="rear_left_wheel_link"/>
    <origin xyz="-0.131 0.1875 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="20"/>
  </joint>
  <link name="rear_left_wheel_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.00126717" ixy="0" ixz="0" iyy="0.002401" iyz="0" izz="0.00126717"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
    </collision>
  </link>

  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="chassis_link"/>
    <child link="rear_right_wheel_link"/>
    <origin xyz="-0.131 -0.1875 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="20"/>
  </joint>
  <link name="rear_right_wheel_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.00126717" ixy="0" ixz="0" iyy="0.002401" iyz="0" izz="0.00126717"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.098" length="0.04"/></geometry>
    </collision>
  </link>
</robot>

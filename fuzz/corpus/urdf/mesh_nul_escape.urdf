<?xml version="1.0"?>
<!--
  diffbot: the paper's two-wheel-plus-caster robot (Cornejo et al. 2018).

  Frames follow REP-103 (x forward, y left, z up, SI units, radians). base_link sits at the
  midpoint of the wheel axle, so its pose is the pose the kinematics (paper eqs 14-17) talk
  about; it is r = 0.06 m above the ground when the robot stands on its wheels.

  From the paper: wheel radius r = 0.06 m, wheel centres at y = +-b = +-0.275 m.
  Not in the paper, chosen as plausible for a robot of this size carrying an NI myRIO
  (0.19 kg), two geared DC motors (about 0.3 kg each with brackets), a 12 V battery
  (about 0.6 kg) and an aluminium deck (about 1.1 kg):
    chassis 2.5 kg, centre of mass 0.10 m behind the axle (so the caster carries about a third
            of the weight and the robot cannot tip forward under the torque limits used);
    wheels  0.20 kg each, solid discs 0.03 m wide;
    caster  0.05 kg ball, 0.02 m radius, 0.28 m behind the axle.
  Inertias are those of the solid shapes with these masses, written out here (the loader never
  recomputes them):
    box  m, (a, b, c):  Ixx = m (b^2 + c^2) / 12, Iyy = m (a^2 + c^2) / 12, Izz = m (a^2 + b^2) / 12
         2.5 kg, (0.40, 0.46, 0.08): Ixx = 0.045417, Iyy = 0.034667, Izz = 0.077417
    disc m, r, h (axis y): Iyy = m r^2 / 2 = 0.00036, Ixx = Izz = m (3 r^2 + h^2) / 12 = 0.000195
    ball m, r:  I = 2 m r^2 / 5 = 8e-6
  Wheel collision: a true cylinder here; the simulator replaces it by a sphere of the wheel radius
  by default (physics.wheel_collision), see docs/physics.md for why and what was measured.
-->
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
      <geometry><mesh filename="file:///tmp/m.stl%00.obj"/></geometry>
      <material name="deck_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.10 0 0.02" rpy="0 0 0"/>
      <geometry><mesh filename="file:///tmp/m.stl%00.obj"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.20"/>
      <inertia ixx="0.000195" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.000195"/>
    </inertial>
    <visual>
      <!-- URDF cylinders lie along z: roll by pi/2 to lay the wheel along the axle (y). -->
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

  <!-- Positive wheel speed about +y drives the robot forward (+x). The effort limit is the wheel
       motor's torque limit (motor.max_torque_Nm when a scenario does not set it): 2 N m, as the
       first version used; 5 N m pitches the robot forward by about 9 degrees. -->
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.275 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2" velocity="30"/>
  </joint>

  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.275 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2" velocity="30"/>
  </joint>

  <!-- A ball caster, fixed to the chassis; it slides on the ground without friction
       (physics.caster_friction), which is what a free-turning caster does to first order. -->
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.28 0 -0.04" rpy="0 0 0"/>
  </joint>
</robot>

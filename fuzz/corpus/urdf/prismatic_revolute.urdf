<robot name="p">
<link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
<link name="l"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><cylinder radius="0.05" length="0.02"/></geometry></visual><collision><geometry><cylinder radius="0.05" length="0.02"/></geometry></collision></link>
<link name="r"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
<joint name="left_wheel_joint" type="revolute"><parent link="base"/><child link="l"/><origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="2" velocity="1"/></joint>
<joint name="right_wheel_joint" type="prismatic"><parent link="base"/><child link="r"/><origin xyz="0 -0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.1" effort="2" velocity="1"/></joint>
</robot>

<robot name="m">
<link name="base_link"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><mesh filename="package://nobody/meshes/base.stl" scale="0.001 0.001 0.001"/></geometry></visual></link>
<link name="left_wheel"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial><collision><geometry><mesh filename="file:///nonexistent/wheel.dae" scale="1 -1 1"/></geometry></collision></link>
<link name="right_wheel"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial><collision><geometry><mesh filename="wheel.obj" scale="0 1 1"/></geometry></collision></link>
<joint name="left_wheel_joint" type="continuous"><parent link="base_link"/><child link="left_wheel"/><origin xyz="0 0.2 0"/><axis xyz="0 1 0"/></joint>
<joint name="right_wheel_joint" type="continuous"><parent link="base_link"/><child link="right_wheel"/><origin xyz="0 -0.2 0"/><axis xyz="0 1 0"/></joint>
</robot>

<robot name="m">
<link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><mesh filename="x.stl"/></geometry></visual><collision><geometry><mesh filename="x.stl"/></geometry></collision></link>
<link name="f"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
<joint name="j" type="floating"><parent link="base"/><child link="f"/><origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
</robot>

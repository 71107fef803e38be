<robot name="cycle">
<link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
<link name="b"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
<joint name="ab" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
<joint name="ba" type="fixed"><parent link="b"/><child link="a"/><origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
</robot>

<robot name="one"><link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
</robot>

<robot name="b"><link name="base"><inertial><mass value="nan"/><inertia ixx="1e309" ixy="0" ixz="0" iyy="-1" iyz="0" izz="abc"/></inertial></link></robot>

<robot name="n"><link name="base"/></robot>

<?xml version="1.0"?>
<robot name="r">
  <link name="base">
    <collision><geometry><mesh filename="../../meshes/wedge.obj"/></geometry></collision>
  </link>
</robot>

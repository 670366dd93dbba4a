<?xml version="1.0"?>
<!-- Quadrotor-like UAV: one rigid body (hub + four arms with rotors) of
     0.5 kg; base frame at the centre of the hub. -->
<robot name="quadrotor">
  <link name="base_link">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="2.5e-03" ixy="0" ixz="0" iyy="2.5e-03" iyz="0" izz="4.5e-03"/>
    </inertial>
    <visual><geometry><box size="0.1 0.1 0.04"/></geometry></visual>
    <collision><geometry><box size="0.1 0.1 0.04"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0.7853981633974483"/><geometry><box size="0.36 0.02 0.01"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/><geometry><box size="0.36 0.02 0.01"/></geometry></collision>
  </link>
</robot>

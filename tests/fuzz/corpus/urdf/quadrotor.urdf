<?xml version="1.0"?>
<!-- Quadrotor-like UAV for the lab arena (SPEC §1, thesis Sect. 2.2.2): a hub with two
     diagonal arms, four rotors of 0.1 m diameter whose centres sit 0.15 m from the hub
     centre (0.30 m motor-to-motor span, ~0.40 m tip to tip), 0.52 kg in all.
     The base frame is at the centre of the hub, x forward, z up.

     sim/uav.cc reads this structure:
     - rotor_* links fixed to base_link: the rotor centres (exactly four). A rotor's
       reaction-torque sign follows its position: rotors on the x*y > 0 diagonal spin
       clockwise seen from above (reaction torque +z), the others counter-clockwise.
     - A two-axis gimbal below the hub: revolute joint gimbal_roll (axis x of the base)
       then gimbal_tilt (axis y of the roll link), joint frames not rotated. A
       roll/tilt pair rather than pan/tilt: the camera looks straight down, where a
       pan/tilt gimbal is singular (pan undefined at the nadir).
     - camera_link fixed to gimbal_tilt_link, rotated so that its +x (the optical axis,
       render::BodyCamera convention: +z image up) points down at zero joint angles;
       image up is then the UAV's forward direction.
     The whole vehicle is one rigid body in Bullet (the gimbal is moved kinematically). -->
<robot name="quadrotor">
  <material name="rotor"><color rgba="0.15 0.15 0.15 0.8"/></material>
  <material name="gimbal"><color rgba="0.3 0.3 0.3 1"/></material>
  <material name="lens"><color rgba="0.05 0.05 0.1 1"/></material>

  <link name="base_link">
    <inertial>
      <mass value="0.44"/>
      <inertia ixx="2.5e-03" ixy="0" ixz="0" iyy="2.5e-03" iyz="0" izz="4.5e-03"/>
    </inertial>
    <visual><geometry><box size="0.1 0.1 0.04"/></geometry></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0.7853981633974483"/><geometry><box size="0.30 0.02 0.01"/></geometry></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/><geometry><box size="0.30 0.02 0.01"/></geometry></visual>
    <collision><geometry><box size="0.1 0.1 0.04"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0.7853981633974483"/><geometry><box size="0.30 0.02 0.01"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/><geometry><box size="0.30 0.02 0.01"/></geometry></collision>
  </link>

  <link name="rotor_fl">
    <inertial><mass value="0.01"/><inertia ixx="7e-06" ixy="0" ixz="0" iyy="7e-06" iyz="0" izz="1.2e-05"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.005"/></geometry><material name="rotor"/></visual>
    <collision><geometry><cylinder radius="0.05" length="0.005"/></geometry></collision>
  </link>
  <link name="rotor_fr">
    <inertial><mass value="0.01"/><inertia ixx="7e-06" ixy="0" ixz="0" iyy="7e-06" iyz="0" izz="1.2e-05"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.005"/></geometry><material name="rotor"/></visual>
    <collision><geometry><cylinder radius="0.05" length="0.005"/></geometry></collision>
  </link>
  <link name="rotor_rl">
    <inertial><mass value="0.01"/><inertia ixx="7e-06" ixy="0" ixz="0" iyy="7e-06" iyz="0" izz="1.2e-05"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.005"/></geometry><material name="rotor"/></visual>
    <collision><geometry><cylinder radius="0.05" length="0.005"/></geometry></collision>
  </link>
  <link name="rotor_rr">
    <inertial><mass value="0.01"/><inertia ixx="7e-06" ixy="0" ixz="0" iyy="7e-06" iyz="0" izz="1.2e-05"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.005"/></geometry><material name="rotor"/></visual>
    <collision><geometry><cylinder radius="0.05" length="0.005"/></geometry></collision>
  </link>
  <joint name="rotor_fl_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_fl"/><origin xyz="0.10606601717798213 0.10606601717798213 0.01" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_fr_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_fr"/><origin xyz="0.10606601717798213 -0.10606601717798213 0.01" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_rl_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_rl"/><origin xyz="-0.10606601717798213 0.10606601717798213 0.01" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_rr_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_rr"/><origin xyz="-0.10606601717798213 -0.10606601717798213 0.01" rpy="0 0 0"/>
  </joint>

  <link name="gimbal_roll_link">
    <inertial><mass value="0.01"/><inertia ixx="1.5e-06" ixy="0" ixz="0" iyy="1.5e-06" iyz="0" izz="1.5e-06"/></inertial>
    <visual><geometry><box size="0.03 0.03 0.03"/></geometry><material name="gimbal"/></visual>
  </link>
  <joint name="gimbal_roll" type="revolute">
    <parent link="base_link"/><child link="gimbal_roll_link"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="0.1" velocity="10"/>
  </joint>
  <link name="gimbal_tilt_link">
    <inertial><mass value="0.01"/><inertia ixx="1.5e-06" ixy="0" ixz="0" iyy="1.5e-06" iyz="0" izz="1.5e-06"/></inertial>
    <visual><geometry><box size="0.02 0.04 0.02"/></geometry><material name="gimbal"/></visual>
  </link>
  <joint name="gimbal_tilt" type="revolute">
    <parent link="gimbal_roll_link"/><child link="gimbal_tilt_link"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="0.1" velocity="10"/>
  </joint>
  <link name="camera_link">
    <inertial><mass value="0.02"/><inertia ixx="3e-06" ixy="0" ixz="0" iyy="4.2e-06" iyz="0" izz="4.2e-06"/></inertial>
    <visual><geometry><box size="0.03 0.04 0.03"/></geometry><material name="lens"/></visual>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="gimbal_tilt_link"/><child link="camera_link"/>
    <origin xyz="0 0 -0.02" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>

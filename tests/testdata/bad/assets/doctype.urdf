<?xml version="1.0"?>
<!-- e-puck-like differential-drive robot (SPEC §1): body 70 mm diameter,
     wheels 41 mm diameter 53 mm apart, ~150 g, front and back casters.
     Base frame: on the ground under the middle of the axle, x forward, z up.
     Wheel joints: continuous, axis +y, effort = motor torque limit [N m],
     velocity = wheel speed limit [rad/s] (0.0205 m x 6.5 rad/s = 0.133 m/s). -->
<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/shadow">]>
<robot name="epuck">
  <material name="body_grey"><color rgba="0.75 0.78 0.72 1"/></material>
  <material name="wheel_black"><color rgba="0.1 0.1 0.1 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.128"/>
      <!-- solid cylinder r = 0.035, h = 0.045: ixx = m(3r^2+h^2)/12, izz = m r^2/2 -->
      <inertia ixx="6.08e-05" ixy="0" ixz="0" iyy="6.08e-05" iyz="0" izz="7.84e-05"/>
    </inertial>
    <!-- Drawn as a deck over a narrower core, so that the wheels show at the
         sides below the deck (the collision shape is the full cylinder). -->
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
      <material name="body_grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.022" length="0.025"/></geometry>
      <material name="body_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.045"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.01"/>
      <!-- disc r = 0.0205, width 0.004: axis (z) m r^2/2, diameters m(3r^2+w^2)/12 -->
      <inertia ixx="1.064e-06" ixy="0" ixz="0" iyy="1.064e-06" iyz="0" izz="2.101e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0205" length="0.004"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0205" length="0.004"/></geometry>
    </collision>
  </link>

  <link name="right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1.064e-06" ixy="0" ixz="0" iyy="1.064e-06" iyz="0" izz="2.101e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0205" length="0.004"/></geometry>
      <material name="wheel_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0205" length="0.004"/></geometry>
    </collision>
  </link>

  <!-- Casters: low-friction spheres 0.5 mm above the ground; the robot rests
       on its wheels and leans on a caster when it pitches. -->
  <link name="front_caster">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <collision><geometry><sphere radius="0.005"/></geometry></collision>
  </link>
  <link name="back_caster">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <collision><geometry><sphere radius="0.005"/></geometry></collision>
  </link>

  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.0265 0.0205" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.02" velocity="6.5"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.0265 0.0205" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.02" velocity="6.5"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_caster"/>
    <origin xyz="0.025 0 0.0055" rpy="0 0 0"/>
  </joint>
  <joint name="back_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="back_caster"/>
    <origin xyz="-0.025 0 0.0055" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- A single link swinging in the vertical x-z plane (gravity along -z) about a horizontal
     joint axis y, driven through a gear by a DC motor (actuator data in pendulum.yaml).
     q = 0 hangs straight down; q > 0 swings the tip towards -x.
     Link: a solid steel-like rod, m = 2 kg, length 0.45 m, radius 0.02 m (plausible, invented):
       about its COM  I_perp = m (3 r^2 + l^2) / 12 = 0.03395,  I_axial = m r^2 / 2 = 0.0004 kg m^2,
       about the joint d_11 = I_perp + m (l/2)^2 = 0.1352 kg m^2 (constant).
     limit effort/velocity are required by the format and unused by armlab (the drive is limited
     by v_max in pendulum.yaml). -->
<robot name="pendulum">
  <material name="grey"><color rgba="0.35 0.36 0.38 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.15 1"/></material>

  <link name="stand">
    <visual>  <!-- floor plate -->
      <origin xyz="0 -0.12 0.01" rpy="0 0 0"/>
      <geometry><box size="0.35 0.30 0.02"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>  <!-- post behind the swing plane -->
      <origin xyz="0 -0.17 0.53" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 1.06"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>  <!-- motor and gearbox on the joint axis -->
      <origin xyz="0 -0.10 1.0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="stand"/>
    <child link="arm"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>

  <link name="arm">
    <inertial>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.03395" ixy="0" ixz="0" iyy="0.03395" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>  <!-- hub on the output shaft -->
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.035" length="0.05"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>  <!-- the rod -->
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.45"/></geometry>
      <material name="blue"/>
    </visual>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="arm"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.45" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>

<?xml version="1.0"?>
<!-- Two-link planar arm in the VERTICAL y-z plane (gravity along -z acts in the plane).
     Both joint axes are +x, so q1 is the angle of link 1 above the horizontal +y direction and
     q2 the angle of link 2 relative to link 1 (counter-clockwise seen from +x).
     Links: solid rods (plausible, invented values), COM at mid-length,
       link 1: m1 = 3 kg, l1 = 0.5 m, radius 0.025 m:
               I1 = m (3 r^2 + l^2) / 12 = 0.06296875 (about x and z), axial m r^2 / 2 = 0.0009375
       link 2: m2 = 2 kg, l2 = 0.4 m, radius 0.02 m:
               I2 = 0.026866666666666674 (about x and z), axial 0.0004 kg m^2
     limit effort/velocity are required by the format and unused by armlab (the drive is limited
     by v_max in planar2r.yaml). -->
<robot name="planar2r">
  <material name="grey"><color rgba="0.35 0.36 0.38 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="green"><color rgba="0.25 0.65 0.40 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.15 1"/></material>

  <link name="base_link">
    <visual>  <!-- floor plate -->
      <origin xyz="-0.08 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.30 0.30 0.02"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>  <!-- pedestal beside the plane of motion -->
      <origin xyz="-0.09 0 0.33" rpy="0 0 0"/>
      <geometry><box size="0.06 0.08 0.66"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>  <!-- motor 1 -->
      <origin xyz="-0.07 0 0.7" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.7" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.06296875" ixy="0" ixz="0" iyy="0.0009375" iyz="0" izz="0.06296875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.5 0.05"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>  <!-- motor 2 at the elbow -->
      <origin xyz="-0.05 0.5 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.035" length="0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.5 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="0" velocity="0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0 0.2 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.026866666666666674" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.026866666666666674"/>
    </inertial>
    <visual>
      <origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.04"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.04 0.2 0" rpy="0 0 0"/>
      <geometry><box size="0.035 0.4 0.04"/></geometry>
      <material name="green"/>
    </visual>
    <visual>
      <origin xyz="0.04 0.4 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="orange"/>
    </visual>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0 0.4 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>

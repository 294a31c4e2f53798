<?xml version="1.0"?>
<!-- A seven-joint arm for benchmarks and tests (made up for this project, of the proportions of
     today's 7-axis collaborative arms): a shoulder of three joints, an elbow, a wrist of three.
     Lengths m, masses kg, inertias kg·m² about the centre of mass, efforts N·m, velocities rad/s. -->
<robot name="arm7">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0 -0.03 -0.05" rpy="0 0 0"/><mass value="4.0"/>
      <inertia ixx="0.030" ixy="0" ixz="0" iyy="0.028" iyz="0.004" izz="0.010"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0 -0.07 0.03" rpy="0 0 0"/><mass value="4.0"/>
      <inertia ixx="0.030" ixy="0" ixz="0" iyy="0.010" iyz="-0.004" izz="0.028"/></inertial>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.04 0.02 -0.07" rpy="0 0 0"/><mass value="3.2"/>
      <inertia ixx="0.020" ixy="-0.002" ixz="-0.005" iyy="0.019" iyz="-0.003" izz="0.008"/></inertial>
  </link>
  <link name="link4">
    <inertial><origin xyz="-0.05 0.1 0.03" rpy="0 0 0"/><mass value="3.0"/>
      <inertia ixx="0.018" ixy="0.004" ixz="-0.002" iyy="0.010" iyz="0.003" izz="0.020"/></inertial>
  </link>
  <link name="link5">
    <inertial><origin xyz="0 0.04 -0.11" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.030" ixy="0" ixz="0" iyy="0.026" iyz="0.006" izz="0.006"/></inertial>
  </link>
  <link name="link6">
    <inertial><origin xyz="0.05 0.01 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0.001" iyy="0.005" iyz="0" izz="0.006"/></inertial>
  </link>
  <link name="link7">
    <inertial><origin xyz="0.01 0.01 0.07" rpy="0 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0011" iyz="0" izz="0.0008"/></inertial>
  </link>
  <link name="flange"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.33" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="87" velocity="2.1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="1.7" effort="87" velocity="2.1"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0 -0.31 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="87" velocity="2.1"/></joint>
  <joint name="j4" type="revolute"><parent link="link3"/><child link="link4"/>
    <origin xyz="0.08 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="-0.1" effort="87" velocity="2.1"/></joint>
  <joint name="j5" type="revolute"><parent link="link4"/><child link="link5"/>
    <origin xyz="-0.08 0.38 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="12" velocity="2.6"/></joint>
  <joint name="j6" type="revolute"><parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="3.7" effort="12" velocity="2.6"/></joint>
  <joint name="j7" type="revolute"><parent link="link6"/><child link="link7"/>
    <origin xyz="0.09 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="12" velocity="2.6"/></joint>
  <joint name="j8" type="fixed"><parent link="link7"/><child link="flange"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/></joint>
</robot>

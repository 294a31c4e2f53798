<?xml version="1.0"?>
<!-- A UR5-like six-joint test arm for armctl, written for the project (not a real product's
     parameters): axes along y and z and one reversed, rpy joint origins, inertial frames with
     their own origins and rotations, full inertia tensors with products of inertia, a
     continuous last joint, joint damping and friction, and a fixed tool link carrying mass.
     Lengths m, masses kg, inertias kg·m² about the centre of mass, angles rad. -->
<robot name="arm6">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0101"/>
    </inertial>
  </link>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0.002 0.01 -0.005" rpy="0.1 0 0.2"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102" ixy="0.0004" ixz="-0.0003" iyy="0.0098" iyz="0.0006" izz="0.0066"/>
    </inertial>
  </link>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.0 -0.02 0.2125" rpy="0 0.05 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.1339" ixy="0.0021" ixz="-0.0045" iyy="0.1339" iyz="0.0032" izz="0.0151"/>
    </inertial>
  </link>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0.003 0.001 0.196" rpy="-0.1 0.0 0.3"/>
      <mass value="2.275"/>
      <inertia ixx="0.0312" ixy="-0.0008" ixz="0.0011" iyy="0.0309" iyz="-0.0005" izz="0.0041"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0.01 0.002" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0022" ixy="0.0001" ixz="0" iyy="0.0021" iyz="-0.0002" izz="0.0020"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0.001 0 0.01" rpy="0.2 0.1 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0022" ixy="0" ixz="0.0001" iyy="0.0021" iyz="0" izz="0.0020"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0.06 0" rpy="1.5707963267948966 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="0.00017" ixy="0.00001" ixz="0" iyy="0.00017" iyz="0" izz="0.00015"/>
    </inertial>
  </link>
  <link name="tool0">
    <inertial>
      <origin xyz="0.01 0 0.04" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0.00002" ixz="-0.00003" iyy="0.0005" iyz="0.00001" izz="0.0003"/>
    </inertial>
  </link>

  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="1.2"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.136 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
    <dynamics damping="0.4" friction="1.0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.12 0.425" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.05" upper="3.05" effort="150" velocity="3.15"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.392" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_3" type="continuous">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.095" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="28" velocity="3.2"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
</robot>

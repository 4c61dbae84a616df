<?xml version="1.0"?>
<!--
  waitr built-in model: Kinova Gen3 7-DOF arm holding a tray with a cube on it.
  Authored for the waitr project from published figures:
    - arm kinematics, limits and link inertias: Kinova's Gen3 7-DOF URDF (ros_kortex, V12);
    - position limits of joints 2, 4, 6: the values WAITR plans with (+-2.41, +-2.66, +-2.23);
    - gripper base, tray (0.04394 kg) and cube (0.1715 kg, COM 0.029 m above the
      contact point): the WAITR reference simulation model.
  What URDF cannot express (motor armature, planning torque limits, collision
  boxes, uncertainty, contact parameters) is in kinova_gen3_tray.json beside this file.
  The object is the child of the fixed joint `contact_joint`, whose frame is the
  contact frame (origin at the projection of the object's COM onto the tray, z
  along the contact normal).
-->
<robot name="kinova_gen3_tray">
  <link name="base_link">
    <inertial>
      <origin xyz="-0.000648 -0.000166 0.084487" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.004622" ixy="9e-06" ixz="6e-05" iyy="0.004495" iyz="9e-06" izz="0.002079"/>
    </inertial>
  </link>

  <joint name="joint_1" type="continuous">
    <origin xyz="0 0 0.15643" rpy="3.1416 2.7629e-18 -4.9305e-36"/>
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit effort="39" velocity="1.3963"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="-2.3e-05 -0.010364 -0.07336" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.00457" ixy="1e-06" ixz="2e-06" iyy="0.004831" iyz="0.000448" izz="0.001409"/>
    </inertial>
  </link>

  <joint name="joint_2" type="revolute">
    <origin xyz="0 0.005375 -0.12838" rpy="1.5708 2.1343e-17 -1.1102e-16"/>
    <parent link="shoulder_link"/>
    <child link="half_arm_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.41" upper="2.41" effort="39" velocity="1.3963"/>
  </joint>
  <link name="half_arm_1_link">
    <inertial>
      <origin xyz="-4.4e-05 -0.09958 -0.013278" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.011088" ixy="5e-06" ixz="0" iyy="0.001072" iyz="-0.000691" izz="0.011255"/>
    </inertial>
  </link>

  <joint name="joint_3" type="continuous">
    <origin xyz="0 -0.21038 -0.006375" rpy="-1.5708 1.2326e-32 -2.9122e-16"/>
    <parent link="half_arm_1_link"/>
    <child link="half_arm_2_link"/>
    <axis xyz="0 0 1"/>
    <limit effort="39" velocity="1.3963"/>
  </joint>
  <link name="half_arm_2_link">
    <inertial>
      <origin xyz="-4.4e-05 -0.006641 -0.117892" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.010932" ixy="0" ixz="-7e-06" iyy="0.011127" iyz="0.000606" izz="0.001043"/>
    </inertial>
  </link>

  <joint name="joint_4" type="revolute">
    <origin xyz="0 0.006375 -0.21038" rpy="1.5708 -6.6954e-17 -1.6653e-16"/>
    <parent link="half_arm_2_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.66" upper="2.66" effort="39" velocity="1.3963"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-1.8e-05 -0.075478 -0.015006" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.008147" ixy="-1e-06" ixz="0" iyy="0.000631" iyz="-0.0005" izz="0.008316"/>
    </inertial>
  </link>

  <joint name="joint_5" type="continuous">
    <origin xyz="0 -0.20843 -0.006375" rpy="-1.5708 2.2204e-16 -6.373e-17"/>
    <parent link="forearm_link"/>
    <child link="spherical_wrist_1_link"/>
    <axis xyz="0 0 1"/>
    <limit effort="9" velocity="1.2218"/>
  </joint>
  <link name="spherical_wrist_1_link">
    <inertial>
      <origin xyz="1e-06 -0.009432 -0.063883" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.001596" ixy="0" ixz="0" iyy="0.001607" iyz="0.000256" izz="0.000399"/>
    </inertial>
  </link>

  <joint name="joint_6" type="revolute">
    <origin xyz="0 0.00017505 -0.10593" rpy="1.5708 9.2076e-28 -8.2157e-15"/>
    <parent link="spherical_wrist_1_link"/>
    <child link="spherical_wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.23" upper="2.23" effort="9" velocity="1.2218"/>
  </joint>
  <link name="spherical_wrist_2_link">
    <inertial>
      <origin xyz="1e-06 -0.045483 -0.00965" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.001641" ixy="0" ixz="0" iyy="0.00041" iyz="-0.000278" izz="0.001641"/>
    </inertial>
  </link>

  <joint name="joint_7" type="continuous">
    <origin xyz="0 -0.10593 -0.00017505" rpy="-1.5708 -5.5511e-17 9.6396e-17"/>
    <parent link="spherical_wrist_2_link"/>
    <child link="bracelet_link"/>
    <axis xyz="0 0 1"/>
    <limit effort="9" velocity="1.2218"/>
  </joint>
  <link name="bracelet_link">
    <inertial>
      <origin xyz="-0.000281 -0.011402 -0.029798" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.000587" ixy="3e-06" ixz="3e-06" iyy="0.000369" iyz="0.000118" izz="0.000609"/>
    </inertial>
  </link>

  <!-- Gripper base, attached directly to the bracelet as in the reference
       simulation model (which has no separate end-effector frame). -->
  <joint name="gripper_base_joint" type="fixed">
    <origin xyz="0 0 -0.0615250000000001" rpy="1.5707 0 0"/>
    <parent link="bracelet_link"/>
    <child link="gripper_base_link"/>
  </joint>
  <link name="gripper_base_link">
    <inertial>
      <origin xyz="6.91e-06 4.4117e-06 0.031656" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="0.0004596" ixy="1.5559e-09" ixz="1.397e-07" iyy="0.0005181" iyz="-1.0325e-11" izz="0.00036051"/>
    </inertial>
  </link>

  <!-- 3D-printed tray held by the gripper. -->
  <joint name="tray_joint" type="fixed">
    <origin xyz="0 -0.14948 0" rpy="0 1.5707 0"/>
    <parent link="gripper_base_link"/>
    <child link="tray_link"/>
  </joint>
  <link name="tray_link">
    <inertial>
      <origin xyz="0 -0.05717 0" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="3.615e-05" ixy="0" ixz="0" iyy="3.615e-05" iyz="0" izz="7.225e-05"/>
    </inertial>
  </link>

  <!-- The unsecured object; this joint's frame is the contact frame. -->
  <joint name="contact_joint" type="fixed">
    <origin xyz="0 -0.075 0.00127" rpy="0 0 0"/>
    <parent link="tray_link"/>
    <child link="object_link"/>
  </joint>
  <link name="object_link">
    <inertial>
      <origin xyz="0 0 0.029" rpy="0 0 0"/>
      <mass value="-1"/>
      <inertia ixx="7.385e-05" ixy="0" ixz="0" iyy="7.385e-05" iyz="0" izz="7.385e-05"/>
    </inertial>
  </link>
</robot>

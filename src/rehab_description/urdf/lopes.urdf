<?xml version="1.0"?>
<!--
  LOPES gait rehabilitation exoskeleton, 9 DoFs (thesis App. A, Fig. A.1(a); Table A.1).
  One file for Pinocchio (controllers) and MuJoCo (simulation).

  Frames (REP-103): x forward, y left, z up. Units: m, kg, kg m^2, rad, N, N m.
  Joint order (depth first): pelvis_forward (1, actuated), pelvis_sideways (2, actuated),
  pelvis_vertical (3, passive with weight compensation), then per leg, left first:
  hip_abduction (4), hip_flexion (5), knee_flexion (6).

  Sign conventions (project choice):
    hip_abduction > 0 moves the foot away from the midline (left axis +x, right axis -x);
    hip_flexion  > 0 moves the foot forward (axis -y);
    knee_flexion > 0 moves the shank backward relative to the thigh (axis +y); 0 = fully extended.

  Table A.1 (thesis): thigh ("upper limb") L 0.43 m, L_CoM 0.27 m, m 2.9 kg, J_s1 0.088 kg m^2;
  shank ("lower limb") L 0.37 m, L_CoM 0.17 m, m 2.25 kg, J_s1 0.064 kg m^2 (about the CoM, sagittal axis).
  Pelvis moving masses: 35 kg back/forward, 27 kg left/right (text: "all parts of the robot that move
  in lateral direction (27 kg)"), read here as totals of everything downstream of that joint, legs included.
  Mass bookkeeping: x-carriage 8.0 + y-carriage 5.7 + pelvis 10.0 + 2 x (0.5 + 2.9 + 2.25) = 35.0 kg moving
  forward; 5.7 + 10.0 + 11.3 = 27.0 kg moving sideways; 10.0 + 11.3 = 21.3 kg moving vertically (weight-compensated).

  Every value the thesis does not give is marked "ASSUMED:".
  No actuators, springs or weight compensation are modelled here: the SEAs (Table A.2) and the
  vertical weight compensation belong to the simulator / controllers.
-->
<robot name="lopes">

  <!-- MuJoCo extension: keep static bodies (ankle frames), keep visuals (non-colliding), no inertia fix-ups. -->
  <mujoco>
    <compiler discardvisual="false" fusestatic="false" balanceinertia="false" strippath="false"/>
  </mujoco>

  <link name="world"/>

  <!-- 1: back/forward pelvis translation (actuated). -->
  <joint name="pelvis_forward" type="prismatic">
    <parent link="world"/>
    <child link="pelvis_bf_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <!-- ASSUMED: range +-0.20 m, effort 500 N, velocity 1.5 m/s (thesis gives only 250 W). -->
    <limit lower="-0.20" upper="0.20" effort="500" velocity="1.5"/>
  </joint>
  <link name="pelvis_bf_carriage">
    <inertial>
      <!-- 35 kg - 27 kg = 8.0 kg moves only back/forward (Table A.1). -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="8.0"/>
      <!-- ASSUMED: rotational inertia (irrelevant for a translating body, must be positive for MuJoCo). -->
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>

  <!-- 2: left/right pelvis translation (actuated, translatory SEA). -->
  <joint name="pelvis_sideways" type="prismatic">
    <parent link="pelvis_bf_carriage"/>
    <child link="pelvis_lr_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- ASSUMED: range +-0.15 m, effort 500 N, velocity 1.5 m/s (thesis gives only 690 W). -->
    <limit lower="-0.15" upper="0.15" effort="500" velocity="1.5"/>
  </joint>
  <link name="pelvis_lr_carriage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- ASSUMED: 5.7 kg = 27 kg - pelvis 10.0 kg - legs 11.3 kg (split not given). -->
      <mass value="5.7"/>
      <!-- ASSUMED: rotational inertia (translating body). -->
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>

  <!-- 3: vertical pelvis translation (passive, weight-compensated). -->
  <joint name="pelvis_vertical" type="prismatic">
    <parent link="pelvis_lr_carriage"/>
    <child link="pelvis"/>
    <!-- ASSUMED: hip joint height 0.90 m above the treadmill at q = 0. -->
    <origin xyz="0 0 0.90" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- ASSUMED: range +-0.10 m; effort 0 marks the DoF as unactuated; velocity 1.5 m/s. -->
    <limit lower="-0.10" upper="0.10" effort="0" velocity="1.5"/>
  </joint>
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- ASSUMED: 10.0 kg pelvis frame moving vertically (not given). -->
      <mass value="10.0"/>
      <!-- ASSUMED: rotational inertia (translating body). -->
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.20"/></geometry>
    </visual>
  </link>

  <!-- ===================== left leg ===================== -->
  <!-- 4: hip abduction/adduction (actuated). -->
  <joint name="left_hip_abduction" type="revolute">
    <parent link="pelvis"/>
    <child link="left_hip_abduction_link"/>
    <!-- ASSUMED: hip joint centres 0.10 m left/right of the pelvis centre; ab/ad and flexion axes intersect. -->
    <origin xyz="0 0.10 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <!-- ASSUMED: range -0.35..0.35 rad, effort 100 N m, velocity 6 rad/s (thesis gives only 567 W). -->
    <limit lower="-0.35" upper="0.35" effort="100" velocity="6.0"/>
  </joint>
  <link name="left_hip_abduction_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- ASSUMED: 0.5 kg hip ab/ad bracket at the hip centre (not in Table A.1). -->
      <mass value="0.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
  </link>

  <!-- 5: hip flexion/extension (actuated). -->
  <joint name="left_hip_flexion" type="revolute">
    <parent link="left_hip_abduction_link"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <!-- ASSUMED: range -0.52..1.57 rad, effort 100 N m, velocity 6 rad/s. -->
    <limit lower="-0.52" upper="1.57" effort="100" velocity="6.0"/>
  </joint>
  <link name="left_thigh">
    <inertial>
      <!-- Table A.1: L_CoM 0.27 m below the hip, m 2.9 kg, J_s1 0.088 kg m^2 about the sagittal (y) axis. -->
      <origin xyz="0 0 -0.27" rpy="0 0 0"/>
      <mass value="2.9"/>
      <!-- ASSUMED: ixx = iyy (slender segment), izz 0.005 kg m^2 about the long axis. -->
      <inertia ixx="0.088" ixy="0" ixz="0" iyy="0.088" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.43"/></geometry>
    </visual>
  </link>

  <!-- 6: knee flexion/extension (actuated). Table A.1: thigh length 0.43 m. -->
  <joint name="left_knee_flexion" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- ASSUMED: range -0.05..2.0 rad, effort 100 N m, velocity 6 rad/s. -->
    <limit lower="-0.05" upper="2.0" effort="100" velocity="6.0"/>
  </joint>
  <link name="left_shank">
    <inertial>
      <!-- Table A.1: L_CoM 0.17 m below the knee, m 2.25 kg, J_s1 0.064 kg m^2 about the sagittal (y) axis. -->
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="2.25"/>
      <!-- ASSUMED: ixx = iyy (slender segment), izz 0.003 kg m^2 about the long axis. -->
      <inertia ixx="0.064" ixy="0" ixz="0" iyy="0.064" iyz="0" izz="0.003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.185" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.37"/></geometry>
    </visual>
  </link>

  <!-- Ankle point (VMC end point, App. B). Table A.1: shank length 0.37 m. No ankle joint on LOPES. -->
  <joint name="left_ankle_fixed" type="fixed">
    <parent link="left_shank"/>
    <child link="left_ankle"/>
    <origin xyz="0 0 -0.37" rpy="0 0 0"/>
  </joint>
  <link name="left_ankle"/>

  <!-- ===================== right leg (mirror) ===================== -->
  <joint name="right_hip_abduction" type="revolute">
    <parent link="pelvis"/>
    <child link="right_hip_abduction_link"/>
    <!-- ASSUMED: hip joint centre 0.10 m right of the pelvis centre. -->
    <origin xyz="0 -0.10 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <!-- ASSUMED: range, effort, velocity as the left leg. -->
    <limit lower="-0.35" upper="0.35" effort="100" velocity="6.0"/>
  </joint>
  <link name="right_hip_abduction_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- ASSUMED: 0.5 kg hip ab/ad bracket. -->
      <mass value="0.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
  </link>

  <joint name="right_hip_flexion" type="revolute">
    <parent link="right_hip_abduction_link"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <!-- ASSUMED: range, effort, velocity as the left leg. -->
    <limit lower="-0.52" upper="1.57" effort="100" velocity="6.0"/>
  </joint>
  <link name="right_thigh">
    <inertial>
      <!-- Table A.1 (thigh). -->
      <origin xyz="0 0 -0.27" rpy="0 0 0"/>
      <mass value="2.9"/>
      <!-- ASSUMED: ixx = iyy, izz 0.005 kg m^2. -->
      <inertia ixx="0.088" ixy="0" ixz="0" iyy="0.088" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.43"/></geometry>
    </visual>
  </link>

  <joint name="right_knee_flexion" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- ASSUMED: range, effort, velocity as the left leg. -->
    <limit lower="-0.05" upper="2.0" effort="100" velocity="6.0"/>
  </joint>
  <link name="right_shank">
    <inertial>
      <!-- Table A.1 (shank). -->
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="2.25"/>
      <!-- ASSUMED: ixx = iyy, izz 0.003 kg m^2. -->
      <inertia ixx="0.064" ixy="0" ixz="0" iyy="0.064" iyz="0" izz="0.003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.185" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.37"/></geometry>
    </visual>
  </link>

  <joint name="right_ankle_fixed" type="fixed">
    <parent link="right_shank"/>
    <child link="right_ankle"/>
    <origin xyz="0 0 -0.37" rpy="0 0 0"/>
  </joint>
  <link name="right_ankle"/>

</robot>

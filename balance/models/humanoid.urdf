<?xml version="1.0"?>
<!--
  A 0.50 m, 6.0 kg hobby-size humanoid after the robot of Shirai, Sato, Kanamiya,
  "Evaluation of the computational cost with constrained quadratic programming for
  humanoid robots" (section 5.1, Fig. 3).

  - The root link `waist` is the floating base B (the floating joint is implicit).
  - 20 revolute joints: per leg hip yaw (z), hip roll (x), hip pitch (y), knee pitch (y),
    ankle pitch (y), ankle roll (x); per arm shoulder pitch (y), shoulder roll (x),
    shoulder yaw (z), elbow pitch (y).
  - Standing straight (all joints 0) the soles are at z = 0, the waist origin at z = 0.29 and
    the top of the head (frame `head_top`) at z = 0.50; the ankles are 0.078 m apart laterally.
  - Thigh 0.11 m, shank 0.11 m, ankle height 0.035 m; upper arm 0.075 m, forearm 0.075 m.
  - Sole frames `r_sole` / `l_sole`: at the centre of a 0.10 m x 0.06 m rectangular sole
    (half-lengths 0.05 x 0.03), directly under the ankle, z axis up (the ground normal).
  - Hand points `r_hand` / `l_hand`: the ends of the forearms.
  - Massless links on fixed joints are frames; massive links on fixed joints (the head) are
    welded to their parent body.
  Inertias are those of uniform boxes of the visual sizes.
-->
<robot name="humanoid">
  <!-- floating base B: pelvis and trunk -->
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.00904" ixy="0" ixz="0" iyy="0.00712" iyz="0" izz="0.00592"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.1 0.14 0.16"/></geometry>
    </visual>
  </link>
  <joint name="neck_fixed" type="fixed">
    <parent link="waist"/>
    <child link="head"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000283333" ixy="0" ixz="0" iyy="0.000283333" iyz="0" izz="0.000326667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.06"/></geometry>
    </visual>
  </link>
  <joint name="head_top_fixed" type="fixed">
    <parent link="head"/>
    <child link="head_top"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="head_top"/>

  <!-- right leg -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="waist"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.039 -0.015" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="8.66667e-06" ixy="0" ixz="0" iyy="8.66667e-06" iyz="0" izz="1.2e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.02"/></geometry>
    </visual>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.3" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="2.5e-05" iyz="0" izz="3.2e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.03"/></geometry>
    </visual>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000425833" ixy="0" ixz="0" iyy="0.000399583" iyz="0" izz="0.000119583"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.04 0.05 0.11"/></geometry>
    </visual>
  </link>
  <joint name="r_knee_pitch" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.28"/>
      <inertia ixx="0.000329583" ixy="0" ixz="0" iyy="0.000319667" iyz="0" izz="8.45833e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.04 0.045 0.11"/></geometry>
    </visual>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9e-06" ixy="0" ixz="0" iyy="9e-06" iyz="0" izz="9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </visual>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.22"/>
      <inertia ixx="7.33333e-05" ixy="0" ixz="0" iyy="0.000190667" iyz="0" izz="0.000249333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.02"/></geometry>
    </visual>
  </link>
  <joint name="r_sole_fixed" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/>
  </joint>
  <!-- sole centre: 0.10 m x 0.06 m rectangle, z up -->
  <link name="r_sole"/>

  <!-- left leg -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="waist"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.039 -0.015" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="8.66667e-06" ixy="0" ixz="0" iyy="8.66667e-06" iyz="0" izz="1.2e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.02"/></geometry>
    </visual>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="2.5e-05" iyz="0" izz="3.2e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.03"/></geometry>
    </visual>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000425833" ixy="0" ixz="0" iyy="0.000399583" iyz="0" izz="0.000119583"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.04 0.05 0.11"/></geometry>
    </visual>
  </link>
  <joint name="l_knee_pitch" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.28"/>
      <inertia ixx="0.000329583" ixy="0" ixz="0" iyy="0.000319667" iyz="0" izz="8.45833e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.04 0.045 0.11"/></geometry>
    </visual>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9e-06" ixy="0" ixz="0" iyy="9e-06" iyz="0" izz="9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </visual>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.22"/>
      <inertia ixx="7.33333e-05" ixy="0" ixz="0" iyy="0.000190667" iyz="0" izz="0.000249333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.02"/></geometry>
    </visual>
  </link>
  <joint name="l_sole_fixed" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/>
  </joint>
  <!-- sole centre: 0.10 m x 0.06 m rectangle, z up -->
  <link name="l_sole"/>

  <!-- right arm -->
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="waist"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.075 0.115" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9e-06" ixy="0" ixz="0" iyy="9e-06" iyz="0" izz="9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </visual>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="0.2" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_upper_arm_link">
    <inertial>
      <origin xyz="0 0 -0.0175" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.77083e-05" ixy="0" ixz="0" iyy="1.77083e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.035"/></geometry>
    </visual>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="3.75e-05" ixy="0" ixz="0" iyy="3.75e-05" iyz="0" izz="2.7e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.04"/></geometry>
    </visual>
  </link>
  <joint name="r_elbow_pitch" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.0375" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="8.15625e-05" ixy="0" ixz="0" iyy="8.15625e-05" iyz="0" izz="2.25e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0375" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.075"/></geometry>
    </visual>
  </link>
  <joint name="r_hand_fixed" type="fixed">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.075" rpy="0 0 0"/>
  </joint>
  <!-- hand point -->
  <link name="r_hand"/>

  <!-- left arm -->
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="waist"/>
    <child link="l_shoulder_link"/>
    <origin xyz="0 0.075 0.115" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9e-06" ixy="0" ixz="0" iyy="9e-06" iyz="0" izz="9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </visual>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_link"/>
    <child link="l_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_upper_arm_link">
    <inertial>
      <origin xyz="0 0 -0.0175" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1.77083e-05" ixy="0" ixz="0" iyy="1.77083e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0175" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.035"/></geometry>
    </visual>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_upper_arm_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="3.75e-05" ixy="0" ixz="0" iyy="3.75e-05" iyz="0" izz="2.7e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.04"/></geometry>
    </visual>
  </link>
  <joint name="l_elbow_pitch" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0" effort="2.5" velocity="6.0"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.0375" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="8.15625e-05" ixy="0" ixz="0" iyy="8.15625e-05" iyz="0" izz="2.25e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0375" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.075"/></geometry>
    </visual>
  </link>
  <joint name="l_hand_fixed" type="fixed">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.075" rpy="0 0 0"/>
  </joint>
  <!-- hand point -->
  <link name="l_hand"/>
</robot>

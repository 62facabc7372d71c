<?xml version="1.0"?>
<!--
  Seed 003's lower limb (DESIGN.md §6, §9.1): the one source of the twin's geometry and mass
  properties. Read by sim/twin (urdfdom -> generated MJCF) and checked against the host's
  kinematics (common/leg4.hpp, biped.hpp) and config/gait.toml / config/sole.toml by
  tests/sim/test_twin_model.cpp.

  Frames: every link frame is parallel to the trunk frame when all URDF angles are 0, which is
  the straight stance (host leg4 angles theta = (-90 deg, 0, 0, 0)). Trunk frame = the host's
  body frame B (x forward, y left, z up). URDF angle = host angle - offset, offset
  (-pi/2, 0, 0, 0) for both legs, sign +1 (sim/twin/README.md): the joint axes are the D-H z
  axes of leg4 at the straight stance; the right leg is the left mirrored in the x-z plane, so
  its positions are M p and its axes -M a (M = diag(1, -1, 1)), hence the right hip roll axis -x.

  Geometry (seed 003 §2.1, gait.toml [robot]): hip roll axis h = 0.15 m below B and d = 0.1 m
  to the side; hip pitch l1 = 0.05 m further out; thigh l2 = 0.4 m; shank l3 = 0.5 m.
  The ankle point lies on the sole (zero foot height), as the host's biped.hpp assumes; the
  sole footprint is 0.20 x 0.10 m (sole.toml [mesh] box_size_m), heel 0.08 m behind and toe
  0.12 m ahead of the ankle (gait.toml foot_heel_m / foot_toe_m).

  Masses: the seed gives none. Chosen: 40 kg total (gait.toml mass_kg); per leg 3.6 kg (hip
  0.8, thigh 1.5, shank 0.9, foot 0.4: M107-class modules of ~0.8 kg at hip and knee plus
  carbon tubes); trunk 32.8 kg, its COM 0.09 m above B so that the whole robot's COM is at
  B's height (within 1 mm) at gait.toml's stance (B 0.9 m high: knee bend 1.18 rad). Inertias: uniform boxes / rods about the
  COM (chosen). Motor (gear ratio 36, rotor inertia 1.5e-4 kg m^2 -> armature J_m N^2,
  viscous 0.8 N m s/rad, Coulomb 4 N m) come from config/joint_m107.toml, the one source of
  joint-module parameters, not from this file. Joint limits: chosen (human-like ranges about
  the straight stance); effort 360 N m (seed 003 §5.1 M107 maximum torque); velocity chosen.
-->
<robot name="plantar_biped">
  <!-- trunk: 32.8 kg box 0.25 x 0.40 x 0.60 m (chosen), COM 0.09 m above B (chosen) -->
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="32.8"/>
      <inertia ixx="1.4213" ixy="0" ixz="0" iyy="1.1549" iyz="0" izz="0.6081"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.25 0.40 0.60"/></geometry>
    </collision>
  </link>

  <!-- ===== left leg ===== -->
  <link name="l_hip">  <!-- 0.8 kg hip-roll housing (chosen), COM half way to the pitch axis -->
    <inertial>
      <origin xyz="0 0.025 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <link name="l_thigh">  <!-- 1.5 kg, COM 0.17 m below the hip (chosen), rod 0.4 m -->
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0200" ixy="0" ixz="0" iyy="0.0200" iyz="0" izz="0.0020"/>
    </inertial>
  </link>
  <link name="l_shank">  <!-- 0.9 kg, COM 0.2 m below the knee (chosen), rod 0.5 m -->
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0190" ixy="0" ixz="0" iyy="0.0190" iyz="0" izz="0.0010"/>
    </inertial>
  </link>
  <link name="l_foot">  <!-- 0.4 kg plate 0.2 x 0.1 x 0.04 m (chosen); origin = ankle point -->
    <inertial>
      <origin xyz="0.02 0 0.02" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00039" ixy="0" ixz="0" iyy="0.00139" iyz="0" izz="0.00167"/>
    </inertial>
    <collision>  <!-- the sole footprint; its bottom face at the ankle point's height -->
      <origin xyz="0.02 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.20 0.10 0.02"/></geometry>
    </collision>
  </link>

  <joint name="l_hip_roll" type="revolute">
    <parent link="trunk"/><child link="l_hip"/>
    <origin xyz="0 0.1 -0.15" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="360" velocity="10"/>  <!-- chosen: 20 deg in, 34 out -->
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip"/><child link="l_thigh"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="360" velocity="10"/>  <!-- chosen: 103 deg flexion -->
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/><child link="l_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="2.4" effort="360" velocity="10"/>  <!-- chosen -->
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/><child link="l_foot"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="360" velocity="10"/>  <!-- chosen -->
  </joint>

  <!-- ===== right leg: the left mirrored (positions y -> -y, axes -M a) ===== -->
  <link name="r_hip">
    <inertial>
      <origin xyz="0 -0.025 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0200" ixy="0" ixz="0" iyy="0.0200" iyz="0" izz="0.0020"/>
    </inertial>
  </link>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0190" ixy="0" ixz="0" iyy="0.0190" iyz="0" izz="0.0010"/>
    </inertial>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.02 0 0.02" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00039" ixy="0" ixz="0" iyy="0.00139" iyz="0" izz="0.00167"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.20 0.10 0.02"/></geometry>
    </collision>
  </link>

  <joint name="r_hip_roll" type="revolute">
    <parent link="trunk"/><child link="r_hip"/>
    <origin xyz="0 -0.1 -0.15" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="360" velocity="10"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip"/><child link="r_thigh"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="360" velocity="10"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/><child link="r_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="2.4" effort="360" velocity="10"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/><child link="r_foot"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="360" velocity="10"/>
  </joint>
</robot>

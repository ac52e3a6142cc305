<?xml version="1.0"?>
<!-- KUKA LWR4 arm carrying a Schunk SDH2-style three-finger hand, written for artrack from
     published dimensions: LWR4 standard DH (a = 0, d = 0.3105, 0, 0.4, 0, 0.39, 0, 0.078 m,
     alpha = pi/2, -pi/2, -pi/2, pi/2, pi/2, -pi/2, 0; limits +-170 deg on joints 1, 3, 5, 7 and
     +-120 deg on 2, 4, 6) and SDH2 finger bases at (0.01905, +-0.033, 0.0745) m and the thumb at
     (-0.03811, 0, 0.0745) m from the palm, proximal links 0.0865 m, distal links 0.068 m.
     Link frame i (i = 1..7) is DH frame i-1 turned by q_i about its z axis, so joint i+1 carries
     the fixed tail Tz(d_i) Rx(alpha_i) of DH row i in its <origin>. Geometry is primitive and of
     realistic size; it is not KUKA's or Schunk's CAD. The forearm and flange cylinders stop short of
     the wrist centre, which the wrist ball covers, so that bending joint 6 never makes links 5 and 7
     intersect. 18 links, 15 revolute joints (one mimic),
     22 keypoints, as in Rauch et al. 2019. -->
<robot name="kuka_lwr4_sdh2" version="1.1">
  <material name="kuka_orange"><color rgba="0.93 0.42 0.05 1"/></material>
  <material name="kuka_grey"><color rgba="0.55 0.56 0.58 1"/></material>
  <material name="sdh_grey"><color rgba="0.30 0.31 0.34 1"/></material>
  <material name="sdh_light"><color rgba="0.72 0.73 0.75 1"/></material>
  <material name="sdh_pad"><color rgba="0.08 0.08 0.09 1"/></material>
  <link name="lwr_arm_0_link">
    <visual><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.11"/></geometry><material name="kuka_grey"/></visual>
    <keypoint name="base" xyz="0.09 0 0.06"/>
    <inertial><origin xyz="0 0 0.055"/><mass value="4.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_1_link">
    <visual><origin xyz="0 0 0.205" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.19"/></geometry><material name="kuka_orange"/></visual>
    <keypoint name="link1_side" xyz="0 0.07 0.15"/>
    <keypoint name="link1_front" xyz="0.07 0 0.2"/>
    <inertial><origin xyz="0 0 0.2"/><mass value="2.7"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_2_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="kuka_grey"/></visual>
    <visual><origin xyz="0 0.095 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.07" length="0.13"/></geometry><material name="kuka_orange"/></visual>
    <keypoint name="shoulder" xyz="0 0 0.07"/>
    <keypoint name="link2_side" xyz="0 0.1 0.07"/>
    <inertial><origin xyz="0 0.1 0"/><mass value="2.7"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_3_link">
    <visual><origin xyz="0 0 0.3" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.2"/></geometry><material name="kuka_orange"/></visual>
    <keypoint name="upper_arm" xyz="0.07 0 0.3"/>
    <inertial><origin xyz="0 0 0.3"/><mass value="2.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_4_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="kuka_grey"/></visual>
    <visual><origin xyz="0 -0.0925 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.068" length="0.125"/></geometry><material name="kuka_orange"/></visual>
    <keypoint name="elbow" xyz="0 0 0.07"/>
    <keypoint name="link4_side" xyz="0 -0.1 0.068"/>
    <inertial><origin xyz="0 -0.1 0"/><mass value="2.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_5_link">
    <visual><origin xyz="0 0 0.2625" rpy="0 0 0"/><geometry><cylinder radius="0.064" length="0.135"/></geometry><material name="kuka_orange"/></visual>
    <keypoint name="forearm" xyz="0.064 0 0.29"/>
    <inertial><origin xyz="0 0 0.29"/><mass value="1.7"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_6_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry><material name="kuka_grey"/></visual>
    <keypoint name="wrist" xyz="0 0 0.06"/>
    <inertial><origin xyz="0 0 0"/><mass value="1.6"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="lwr_arm_7_link">
    <visual><origin xyz="0 0 0.054" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.048"/></geometry><material name="kuka_grey"/></visual>
    <keypoint name="flange" xyz="0.045 0 0.05"/>
    <inertial><origin xyz="0 0 0.04"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="lwr_a1_joint" type="revolute"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="lwr_arm_0_link"/><child link="lwr_arm_1_link"/><axis xyz="0 0 1"/><limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.9"/></joint>
  <joint name="lwr_a2_joint" type="revolute"><origin xyz="0 0 0.3105" rpy="1.5707963267948966 0 0"/><parent link="lwr_arm_1_link"/><child link="lwr_arm_2_link"/><axis xyz="0 0 1"/><limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.9"/></joint>
  <joint name="lwr_a3_joint" type="revolute"><origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><parent link="lwr_arm_2_link"/><child link="lwr_arm_3_link"/><axis xyz="0 0 1"/><limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.9"/></joint>
  <joint name="lwr_a4_joint" type="revolute"><origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/><parent link="lwr_arm_3_link"/><child link="lwr_arm_4_link"/><axis xyz="0 0 1"/><limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.9"/></joint>
  <joint name="lwr_a5_joint" type="revolute"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><parent link="lwr_arm_4_link"/><child link="lwr_arm_5_link"/><axis xyz="0 0 1"/><limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.9"/></joint>
  <joint name="lwr_a6_joint" type="revolute"><origin xyz="0 0 0.39" rpy="1.5707963267948966 0 0"/><parent link="lwr_arm_5_link"/><child link="lwr_arm_6_link"/><axis xyz="0 0 1"/><limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.9"/></joint>
  <joint name="lwr_a7_joint" type="revolute"><origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><parent link="lwr_arm_6_link"/><child link="lwr_arm_7_link"/><axis xyz="0 0 1"/><limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.9"/></joint>
  <link name="sdh2_palm_link">
    <visual><origin xyz="0 0 0.006" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.012"/></geometry><material name="sdh_grey"/></visual>
    <visual><origin xyz="0 0 0.043" rpy="0 0 0"/><geometry><box size="0.086 0.11 0.062"/></geometry><material name="sdh_grey"/></visual>
    <keypoint name="palm_a" xyz="0.043 0.03 0.05"/>
    <keypoint name="palm_b" xyz="-0.043 -0.03 0.05"/>
    <inertial><origin xyz="0 0 0.04"/><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="sdh2_mount_joint" type="fixed"><origin xyz="0 0 0.078" rpy="0 0 0"/><parent link="lwr_arm_7_link"/><child link="sdh2_palm_link"/></joint>
  <link name="sdh2_finger_11_link">
    <visual><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.016" length="0.018"/></geometry><material name="sdh_light"/></visual>
    <keypoint name="sdh2_finger_1_knuckle" xyz="0.016 0 0.009"/>
    <inertial><origin xyz="0 0 0.009"/><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="sdh2_finger_12_link">
    <visual><origin xyz="0 0 0.04325" rpy="0 0 0"/><geometry><cylinder radius="0.0145" length="0.0865"/></geometry><material name="sdh_light"/></visual>
    <keypoint name="sdh2_finger_12_mid" xyz="0.0145 0 0.045"/>
    <inertial><origin xyz="0 0 0.043"/><mass value="0.2"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <link name="sdh2_finger_13_link">
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><capsule radius="0.013" length="0.055"/></geometry><material name="sdh_pad"/></visual>
    <keypoint name="sdh2_finger_13_tip" xyz="0 0 0.068"/>
    <inertial><origin xyz="0 0 0.03"/><mass value="0.15"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="sdh2_finger_11_joint" type="revolute"><origin xyz="0.01905 0.033 0.0745" rpy="0 0 0"/><parent link="sdh2_palm_link"/><child link="sdh2_finger_11_link"/><axis xyz="0 0 1"/><limit lower="0.0" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
  <joint name="sdh2_finger_12_joint" type="revolute"><origin xyz="0 0 0.018" rpy="0 0 0"/><parent link="sdh2_finger_11_link"/><child link="sdh2_finger_12_link"/><axis xyz="0 -1 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
  <joint name="sdh2_finger_13_joint" type="revolute"><origin xyz="0 0 0.0865" rpy="0 0 0"/><parent link="sdh2_finger_12_link"/><child link="sdh2_finger_13_link"/><axis xyz="0 -1 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
  <link name="sdh2_finger_21_link">
    <visual><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.016" length="0.018"/></geometry><material name="sdh_light"/></visual>
    <keypoint name="sdh2_finger_2_knuckle" xyz="0.016 0 0.009"/>
    <inertial><origin xyz="0 0 0.009"/><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="sdh2_finger_22_link">
    <visual><origin xyz="0 0 0.04325" rpy="0 0 0"/><geometry><cylinder radius="0.0145" length="0.0865"/></geometry><material name="sdh_light"/></visual>
    <keypoint name="sdh2_finger_22_mid" xyz="0.0145 0 0.045"/>
    <inertial><origin xyz="0 0 0.043"/><mass value="0.2"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <link name="sdh2_finger_23_link">
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><capsule radius="0.013" length="0.055"/></geometry><material name="sdh_pad"/></visual>
    <keypoint name="sdh2_finger_23_tip" xyz="0 0 0.068"/>
    <inertial><origin xyz="0 0 0.03"/><mass value="0.15"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="sdh2_finger_21_joint" type="revolute"><origin xyz="0.01905 -0.033 0.0745" rpy="0 0 0"/><parent link="sdh2_palm_link"/><child link="sdh2_finger_21_link"/><axis xyz="0 0 1"/><limit lower="-1.5707963267948966" upper="0.0" effort="2" velocity="1"/><mimic joint="sdh2_finger_11_joint" multiplier="-1.0" offset="0"/></joint>
  <joint name="sdh2_finger_22_joint" type="revolute"><origin xyz="0 0 0.018" rpy="0 0 0"/><parent link="sdh2_finger_21_link"/><child link="sdh2_finger_22_link"/><axis xyz="0 -1 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
  <joint name="sdh2_finger_23_joint" type="revolute"><origin xyz="0 0 0.0865" rpy="0 0 0"/><parent link="sdh2_finger_22_link"/><child link="sdh2_finger_23_link"/><axis xyz="0 -1 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
  <link name="sdh2_thumb_1_link">
    <visual><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.016" length="0.018"/></geometry><material name="sdh_light"/></visual>
    <keypoint name="sdh2_thumb_base" xyz="0.016 0 0.009"/>
    <inertial><origin xyz="0 0 0.009"/><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="sdh2_thumb_2_link">
    <visual><origin xyz="0 0 0.04325" rpy="0 0 0"/><geometry><cylinder radius="0.0145" length="0.0865"/></geometry><material name="sdh_light"/></visual>
    <keypoint name="sdh2_thumb_2_mid" xyz="0.0145 0 0.045"/>
    <inertial><origin xyz="0 0 0.043"/><mass value="0.2"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <link name="sdh2_thumb_3_link">
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><capsule radius="0.013" length="0.055"/></geometry><material name="sdh_pad"/></visual>
    <keypoint name="sdh2_thumb_3_tip" xyz="0 0 0.068"/>
    <inertial><origin xyz="0 0 0.03"/><mass value="0.15"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="sdh2_thumb_1_joint" type="fixed"><origin xyz="-0.03811 0 0.0745" rpy="0 0 0"/><parent link="sdh2_palm_link"/><child link="sdh2_thumb_1_link"/></joint>
  <joint name="sdh2_thumb_2_joint" type="revolute"><origin xyz="0 0 0.018" rpy="0 0 0"/><parent link="sdh2_thumb_1_link"/><child link="sdh2_thumb_2_link"/><axis xyz="0 1 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
  <joint name="sdh2_thumb_3_joint" type="revolute"><origin xyz="0 0 0.0865" rpy="0 0 0"/><parent link="sdh2_thumb_2_link"/><child link="sdh2_thumb_3_link"/><axis xyz="0 1 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2" velocity="1"/></joint>
</robot>

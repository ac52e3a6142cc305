<?xml version="1.0"?>
<!-- Seated user s4 of the CPMC scenes (issue 11), written by scenarios/seated/generate.py:
     body scale 0.97, skin (0.47, 0.32, 0.23), shirt (0.5, 0.5, 0.53). Fixed base at the seat (pelvis origin), facing +x.
     Arms: shoulder flexion / abduction / rotation, elbow, wrist flexion / deviation, fingers
     and thumb (the left arm mirrors the right). Primitive geometry of realistic size. -->
<robot name="seated_user">
  <material name="skin"><color rgba="0.47 0.32 0.23 1"/></material>
  <material name="shirt"><color rgba="0.5 0.5 0.53 1"/></material>
  <material name="trousers"><color rgba="0.12 0.12 0.12 1"/></material>
  <material name="hair"><color rgba="0.08 0.06 0.05 1"/></material>
  <material name="features"><color rgba="0.12 0.07 0.06 1"/></material>
  <link name="pelvis">
    <visual><origin xyz="0 0 0.0582" rpy="0 0 0"/><geometry><box size="0.2134 0.3104 0.1164"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.2328 0.0825 0.0582" rpy="0 0 0"/><geometry><box size="0.388 0.1261 0.1164"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.2328 -0.0825 0.0582" rpy="0 0 0"/><geometry><box size="0.388 0.1261 0.1164"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.4074 0.0825 -0.194" rpy="0 0 0"/><geometry><box size="0.1067 0.1067 0.388"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.4074 -0.0825 -0.194" rpy="0 0 0"/><geometry><box size="0.1067 0.1067 0.388"/></geometry><material name="trousers"/></visual>
  </link>
  <link name="torso">
    <visual><origin xyz="0 0 0.3492" rpy="0 0 0"/><geometry><box size="0.194 0.3492 0.4656"/></geometry><material name="shirt"/></visual>
    <keypoint name="chest" xyz="0.097 0 0.4365"/>
  </link>
  <joint name="torso_fix" type="fixed"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="neck">
    <visual><origin xyz="0 0 0.0679" rpy="0 0 0"/><geometry><cylinder radius="0.0485" length="0.1358"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="neck_fix" type="fixed"><parent link="torso"/><child link="neck"/><origin xyz="0 0 0.5626" rpy="0 0 0"/></joint>
  <link name="head">
    <visual><origin xyz="0.0097 0 0.1067" rpy="0 0 0"/><geometry><sphere radius="0.0921"/></geometry><material name="skin"/></visual>
    <visual><origin xyz="0.0921 0.0291 0.1212" rpy="0 0 0"/><geometry><sphere radius="0.0116"/></geometry><material name="features"/></visual>
    <visual><origin xyz="0.0921 -0.0291 0.1212" rpy="0 0 0"/><geometry><sphere radius="0.0116"/></geometry><material name="features"/></visual>
    <visual><origin xyz="0.097 0 0.0679" rpy="0 0 0"/><geometry><box size="0.0097 0.0388 0.0097"/></geometry><material name="features"/></visual>
    <keypoint name="face_centre" xyz="0.097 0 0.1067"/>
  </link>
  <joint name="neck_yaw" type="revolute"><parent link="neck"/><child link="head"/><origin xyz="0 0 0.1358" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6981" upper="0.6981" effort="10" velocity="5"/></joint>
  <link name="hair">
    <visual><origin xyz="-0.034 0 0.1455" rpy="0 0 0"/><geometry><sphere radius="0.097"/></geometry><material name="hair"/></visual>
  </link>
  <joint name="hair_fix" type="fixed"><parent link="head"/><child link="hair"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="left_shoulder_a">
  </link>
  <link name="left_shoulder_b">
  </link>
  <link name="left_upper_arm">
    <visual><origin xyz="0 0 -0.1358" rpy="0 0 0"/><geometry><cylinder radius="0.0436" length="0.2716"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0485"/></geometry><material name="shirt"/></visual>
    <keypoint name="left_shoulder" xyz="0 0 0"/>
  </link>
  <link name="left_forearm">
    <visual><origin xyz="0 0 -0.1164" rpy="0 0 0"/><geometry><cylinder radius="0.0349" length="0.2231"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0388"/></geometry><material name="shirt"/></visual>
    <keypoint name="left_elbow" xyz="0 0 0"/>
  </link>
  <link name="left_wrist_a">
  </link>
  <link name="left_palm">
    <visual><origin xyz="0 0 -0.0485" rpy="0 0 0"/><geometry><box size="0.0727 0.0291 0.097"/></geometry><material name="skin"/></visual>
    <keypoint name="left_wrist" xyz="0 0 0"/>
    <keypoint name="left_hand_centre" xyz="0 0 -0.0485"/>
  </link>
  <link name="left_fingers">
    <visual><origin xyz="0 0 -0.0364" rpy="0 0 0"/><geometry><box size="0.0698 0.0213 0.0727"/></geometry><material name="skin"/></visual>
    <keypoint name="left_fingertips" xyz="0 0 -0.0727"/>
  </link>
  <link name="left_thumb">
    <visual><origin xyz="0 0 -0.0243" rpy="0 0 0"/><geometry><cylinder radius="0.0107" length="0.0485"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="left_shoulder_flex" type="revolute"><parent link="torso"/><child link="left_shoulder_a"/><origin xyz="0 0.194 0.4462" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.6981" upper="2.0944" effort="10" velocity="5"/></joint>
  <joint name="left_shoulder_abd" type="revolute"><parent link="left_shoulder_a"/><child link="left_shoulder_b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="1.5708" effort="10" velocity="5"/></joint>
  <joint name="left_shoulder_rot" type="revolute"><parent link="left_shoulder_b"/><child link="left_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.3963" upper="1.3963" effort="10" velocity="5"/></joint>
  <joint name="left_elbow" type="revolute"><parent link="left_upper_arm"/><child link="left_forearm"/><origin xyz="0 0 -0.2716" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5307" effort="10" velocity="5"/></joint>
  <joint name="left_wrist_flex" type="revolute"><parent link="left_forearm"/><child link="left_wrist_a"/><origin xyz="0 0 -0.2425" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2217" upper="1.2217" effort="10" velocity="5"/></joint>
  <joint name="left_wrist_dev" type="revolute"><parent link="left_wrist_a"/><child link="left_palm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="0.5236" effort="10" velocity="5"/></joint>
  <joint name="left_finger_flex" type="revolute"><parent link="left_palm"/><child link="left_fingers"/><origin xyz="0 0 -0.097" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="1.6581" effort="10" velocity="5"/></joint>
  <joint name="left_thumb_flex" type="revolute"><parent link="left_palm"/><child link="left_thumb"/><origin xyz="0.0291 -0.0097 -0.0291" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.1745" upper="1.0472" effort="10" velocity="5"/></joint>
  <link name="right_shoulder_a">
  </link>
  <link name="right_shoulder_b">
  </link>
  <link name="right_upper_arm">
    <visual><origin xyz="0 0 -0.1358" rpy="0 0 0"/><geometry><cylinder radius="0.0436" length="0.2716"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0485"/></geometry><material name="shirt"/></visual>
    <keypoint name="right_shoulder" xyz="0 0 0"/>
  </link>
  <link name="right_forearm">
    <visual><origin xyz="0 0 -0.1164" rpy="0 0 0"/><geometry><cylinder radius="0.0349" length="0.2231"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0388"/></geometry><material name="shirt"/></visual>
    <keypoint name="right_elbow" xyz="0 0 0"/>
  </link>
  <link name="right_wrist_a">
  </link>
  <link name="right_palm">
    <visual><origin xyz="0 0 -0.0485" rpy="0 0 0"/><geometry><box size="0.0727 0.0291 0.097"/></geometry><material name="skin"/></visual>
    <keypoint name="right_wrist" xyz="0 0 0"/>
    <keypoint name="right_hand_centre" xyz="0 0 -0.0485"/>
  </link>
  <link name="right_fingers">
    <visual><origin xyz="0 0 -0.0364" rpy="0 0 0"/><geometry><box size="0.0698 0.0213 0.0727"/></geometry><material name="skin"/></visual>
    <keypoint name="right_fingertips" xyz="0 0 -0.0727"/>
  </link>
  <link name="right_thumb">
    <visual><origin xyz="0 0 -0.0243" rpy="0 0 0"/><geometry><cylinder radius="0.0107" length="0.0485"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="right_shoulder_flex" type="revolute"><parent link="torso"/><child link="right_shoulder_a"/><origin xyz="0 -0.194 0.4462" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.6981" upper="2.0944" effort="10" velocity="5"/></joint>
  <joint name="right_shoulder_abd" type="revolute"><parent link="right_shoulder_a"/><child link="right_shoulder_b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-0.5236" upper="1.5708" effort="10" velocity="5"/></joint>
  <joint name="right_shoulder_rot" type="revolute"><parent link="right_shoulder_b"/><child link="right_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/><limit lower="-1.3963" upper="1.3963" effort="10" velocity="5"/></joint>
  <joint name="right_elbow" type="revolute"><parent link="right_upper_arm"/><child link="right_forearm"/><origin xyz="0 0 -0.2716" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5307" effort="10" velocity="5"/></joint>
  <joint name="right_wrist_flex" type="revolute"><parent link="right_forearm"/><child link="right_wrist_a"/><origin xyz="0 0 -0.2425" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2217" upper="1.2217" effort="10" velocity="5"/></joint>
  <joint name="right_wrist_dev" type="revolute"><parent link="right_wrist_a"/><child link="right_palm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="0.5236" effort="10" velocity="5"/></joint>
  <joint name="right_finger_flex" type="revolute"><parent link="right_palm"/><child link="right_fingers"/><origin xyz="0 0 -0.097" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.6581" effort="10" velocity="5"/></joint>
  <joint name="right_thumb_flex" type="revolute"><parent link="right_palm"/><child link="right_thumb"/><origin xyz="0.0291 0.0097 -0.0291" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.1745" upper="1.0472" effort="10" velocity="5"/></joint>
</robot>

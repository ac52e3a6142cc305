<?xml version="1.0"?>
<!-- Seated user s3 of the CPMC scenes (issue 11), written by scenarios/seated/generate.py:
     body scale 1.08, skin (0.8, 0.57, 0.44), shirt (0.25, 0.45, 0.3). Fixed base at the seat (pelvis origin), facing +x.
     Arms: shoulder flexion / abduction / rotation, elbow, wrist flexion / deviation, fingers
     and thumb (the left arm mirrors the right). Primitive geometry of realistic size. -->
<robot name="seated_user">
  <material name="skin"><color rgba="0.8 0.57 0.44 1"/></material>
  <material name="shirt"><color rgba="0.25 0.45 0.3 1"/></material>
  <material name="trousers"><color rgba="0.3 0.3 0.35 1"/></material>
  <material name="hair"><color rgba="0.45 0.32 0.15 1"/></material>
  <material name="features"><color rgba="0.12 0.07 0.06 1"/></material>
  <link name="pelvis">
    <visual><origin xyz="0 0 0.0648" rpy="0 0 0"/><geometry><box size="0.2376 0.3456 0.1296"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.2592 0.0918 0.0648" rpy="0 0 0"/><geometry><box size="0.432 0.1404 0.1296"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.2592 -0.0918 0.0648" rpy="0 0 0"/><geometry><box size="0.432 0.1404 0.1296"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.4536 0.0918 -0.216" rpy="0 0 0"/><geometry><box size="0.1188 0.1188 0.432"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.4536 -0.0918 -0.216" rpy="0 0 0"/><geometry><box size="0.1188 0.1188 0.432"/></geometry><material name="trousers"/></visual>
  </link>
  <link name="torso">
    <visual><origin xyz="0 0 0.3888" rpy="0 0 0"/><geometry><box size="0.216 0.3888 0.5184"/></geometry><material name="shirt"/></visual>
    <keypoint name="chest" xyz="0.108 0 0.486"/>
  </link>
  <joint name="torso_fix" type="fixed"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="neck">
    <visual><origin xyz="0 0 0.0756" rpy="0 0 0"/><geometry><cylinder radius="0.054" length="0.1512"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="neck_fix" type="fixed"><parent link="torso"/><child link="neck"/><origin xyz="0 0 0.6264" rpy="0 0 0"/></joint>
  <link name="head">
    <visual><origin xyz="0.0108 0 0.1188" rpy="0 0 0"/><geometry><sphere radius="0.1026"/></geometry><material name="skin"/></visual>
    <visual><origin xyz="0.1026 0.0324 0.135" rpy="0 0 0"/><geometry><sphere radius="0.013"/></geometry><material name="features"/></visual>
    <visual><origin xyz="0.1026 -0.0324 0.135" rpy="0 0 0"/><geometry><sphere radius="0.013"/></geometry><material name="features"/></visual>
    <visual><origin xyz="0.108 0 0.0756" rpy="0 0 0"/><geometry><box size="0.0108 0.0432 0.0108"/></geometry><material name="features"/></visual>
    <keypoint name="face_centre" xyz="0.108 0 0.1188"/>
  </link>
  <joint name="neck_yaw" type="revolute"><parent link="neck"/><child link="head"/><origin xyz="0 0 0.1512" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6981" upper="0.6981" effort="10" velocity="5"/></joint>
  <link name="hair">
    <visual><origin xyz="-0.0378 0 0.162" rpy="0 0 0"/><geometry><sphere radius="0.108"/></geometry><material name="hair"/></visual>
  </link>
  <joint name="hair_fix" type="fixed"><parent link="head"/><child link="hair"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="left_shoulder_a">
  </link>
  <link name="left_shoulder_b">
  </link>
  <link name="left_upper_arm">
    <visual><origin xyz="0 0 -0.1512" rpy="0 0 0"/><geometry><cylinder radius="0.0486" length="0.3024"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.054"/></geometry><material name="shirt"/></visual>
    <keypoint name="left_shoulder" xyz="0 0 0"/>
  </link>
  <link name="left_forearm">
    <visual><origin xyz="0 0 -0.1296" rpy="0 0 0"/><geometry><cylinder radius="0.0389" length="0.2484"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0432"/></geometry><material name="shirt"/></visual>
    <keypoint name="left_elbow" xyz="0 0 0"/>
  </link>
  <link name="left_wrist_a">
  </link>
  <link name="left_palm">
    <visual><origin xyz="0 0 -0.054" rpy="0 0 0"/><geometry><box size="0.081 0.0324 0.108"/></geometry><material name="skin"/></visual>
    <keypoint name="left_wrist" xyz="0 0 0"/>
    <keypoint name="left_hand_centre" xyz="0 0 -0.054"/>
  </link>
  <link name="left_fingers">
    <visual><origin xyz="0 0 -0.0405" rpy="0 0 0"/><geometry><box size="0.0778 0.0238 0.081"/></geometry><material name="skin"/></visual>
    <keypoint name="left_fingertips" xyz="0 0 -0.081"/>
  </link>
  <link name="left_thumb">
    <visual><origin xyz="0 0 -0.027" rpy="0 0 0"/><geometry><cylinder radius="0.0119" length="0.054"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="left_shoulder_flex" type="revolute"><parent link="torso"/><child link="left_shoulder_a"/><origin xyz="0 0.216 0.4968" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.6981" upper="2.0944" effort="10" velocity="5"/></joint>
  <joint name="left_shoulder_abd" type="revolute"><parent link="left_shoulder_a"/><child link="left_shoulder_b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="1.5708" effort="10" velocity="5"/></joint>
  <joint name="left_shoulder_rot" type="revolute"><parent link="left_shoulder_b"/><child link="left_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.3963" upper="1.3963" effort="10" velocity="5"/></joint>
  <joint name="left_elbow" type="revolute"><parent link="left_upper_arm"/><child link="left_forearm"/><origin xyz="0 0 -0.3024" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5307" effort="10" velocity="5"/></joint>
  <joint name="left_wrist_flex" type="revolute"><parent link="left_forearm"/><child link="left_wrist_a"/><origin xyz="0 0 -0.27" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2217" upper="1.2217" effort="10" velocity="5"/></joint>
  <joint name="left_wrist_dev" type="revolute"><parent link="left_wrist_a"/><child link="left_palm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="0.5236" effort="10" velocity="5"/></joint>
  <joint name="left_finger_flex" type="revolute"><parent link="left_palm"/><child link="left_fingers"/><origin xyz="0 0 -0.108" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="1.6581" effort="10" velocity="5"/></joint>
  <joint name="left_thumb_flex" type="revolute"><parent link="left_palm"/><child link="left_thumb"/><origin xyz="0.0324 -0.0108 -0.0324" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.1745" upper="1.0472" effort="10" velocity="5"/></joint>
  <link name="right_shoulder_a">
  </link>
  <link name="right_shoulder_b">
  </link>
  <link name="right_upper_arm">
    <visual><origin xyz="0 0 -0.1512" rpy="0 0 0"/><geometry><cylinder radius="0.0486" length="0.3024"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.054"/></geometry><material name="shirt"/></visual>
    <keypoint name="right_shoulder" xyz="0 0 0"/>
  </link>
  <link name="right_forearm">
    <visual><origin xyz="0 0 -0.1296" rpy="0 0 0"/><geometry><cylinder radius="0.0389" length="0.2484"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0432"/></geometry><material name="shirt"/></visual>
    <keypoint name="right_elbow" xyz="0 0 0"/>
  </link>
  <link name="right_wrist_a">
  </link>
  <link name="right_palm">
    <visual><origin xyz="0 0 -0.054" rpy="0 0 0"/><geometry><box size="0.081 0.0324 0.108"/></geometry><material name="skin"/></visual>
    <keypoint name="right_wrist" xyz="0 0 0"/>
    <keypoint name="right_hand_centre" xyz="0 0 -0.054"/>
  </link>
  <link name="right_fingers">
    <visual><origin xyz="0 0 -0.0405" rpy="0 0 0"/><geometry><box size="0.0778 0.0238 0.081"/></geometry><material name="skin"/></visual>
    <keypoint name="right_fingertips" xyz="0 0 -0.081"/>
  </link>
  <link name="right_thumb">
    <visual><origin xyz="0 0 -0.027" rpy="0 0 0"/><geometry><cylinder radius="0.0119" length="0.054"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="right_shoulder_flex" type="revolute"><parent link="torso"/><child link="right_shoulder_a"/><origin xyz="0 -0.216 0.4968" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.6981" upper="2.0944" effort="10" velocity="5"/></joint>
  <joint name="right_shoulder_abd" type="revolute"><parent link="right_shoulder_a"/><child link="right_shoulder_b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-0.5236" upper="1.5708" effort="10" velocity="5"/></joint>
  <joint name="right_shoulder_rot" type="revolute"><parent link="right_shoulder_b"/><child link="right_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/><limit lower="-1.3963" upper="1.3963" effort="10" velocity="5"/></joint>
  <joint name="right_elbow" type="revolute"><parent link="right_upper_arm"/><child link="right_forearm"/><origin xyz="0 0 -0.3024" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5307" effort="10" velocity="5"/></joint>
  <joint name="right_wrist_flex" type="revolute"><parent link="right_forearm"/><child link="right_wrist_a"/><origin xyz="0 0 -0.27" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2217" upper="1.2217" effort="10" velocity="5"/></joint>
  <joint name="right_wrist_dev" type="revolute"><parent link="right_wrist_a"/><child link="right_palm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="0.5236" effort="10" velocity="5"/></joint>
  <joint name="right_finger_flex" type="revolute"><parent link="right_palm"/><child link="right_fingers"/><origin xyz="0 0 -0.108" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.6581" effort="10" velocity="5"/></joint>
  <joint name="right_thumb_flex" type="revolute"><parent link="right_palm"/><child link="right_thumb"/><origin xyz="0.0324 0.0108 -0.0324" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.1745" upper="1.0472" effort="10" velocity="5"/></joint>
</robot>

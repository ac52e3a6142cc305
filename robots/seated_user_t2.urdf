<?xml version="1.0"?>
<!-- Seated user t2 of the CPMC scenes (issue 11), written by scenarios/seated/generate.py:
     body scale 0.95, skin (0.56, 0.39, 0.29), shirt (0.7, 0.6, 0.2). Fixed base at the seat (pelvis origin), facing +x.
     Arms: shoulder flexion / abduction / rotation, elbow, wrist flexion / deviation, fingers
     and thumb (the left arm mirrors the right). Primitive geometry of realistic size. -->
<robot name="seated_user">
  <material name="skin"><color rgba="0.56 0.39 0.29 1"/></material>
  <material name="shirt"><color rgba="0.7 0.6 0.2 1"/></material>
  <material name="trousers"><color rgba="0.2 0.25 0.35 1"/></material>
  <material name="hair"><color rgba="0.1 0.08 0.06 1"/></material>
  <material name="features"><color rgba="0.12 0.07 0.06 1"/></material>
  <link name="pelvis">
    <visual><origin xyz="0 0 0.057" rpy="0 0 0"/><geometry><box size="0.209 0.304 0.114"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.228 0.0808 0.057" rpy="0 0 0"/><geometry><box size="0.38 0.1235 0.114"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.228 -0.0808 0.057" rpy="0 0 0"/><geometry><box size="0.38 0.1235 0.114"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.399 0.0808 -0.19" rpy="0 0 0"/><geometry><box size="0.1045 0.1045 0.38"/></geometry><material name="trousers"/></visual>
    <visual><origin xyz="0.399 -0.0808 -0.19" rpy="0 0 0"/><geometry><box size="0.1045 0.1045 0.38"/></geometry><material name="trousers"/></visual>
  </link>
  <link name="torso">
    <visual><origin xyz="0 0 0.342" rpy="0 0 0"/><geometry><box size="0.19 0.342 0.456"/></geometry><material name="shirt"/></visual>
    <keypoint name="chest" xyz="0.095 0 0.4275"/>
  </link>
  <joint name="torso_fix" type="fixed"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="neck">
    <visual><origin xyz="0 0 0.0665" rpy="0 0 0"/><geometry><cylinder radius="0.0475" length="0.133"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="neck_fix" type="fixed"><parent link="torso"/><child link="neck"/><origin xyz="0 0 0.551" rpy="0 0 0"/></joint>
  <link name="head">
    <visual><origin xyz="0.0095 0 0.1045" rpy="0 0 0"/><geometry><sphere radius="0.0902"/></geometry><material name="skin"/></visual>
    <visual><origin xyz="0.0902 0.0285 0.1187" rpy="0 0 0"/><geometry><sphere radius="0.0114"/></geometry><material name="features"/></visual>
    <visual><origin xyz="0.0902 -0.0285 0.1187" rpy="0 0 0"/><geometry><sphere radius="0.0114"/></geometry><material name="features"/></visual>
    <visual><origin xyz="0.095 0 0.0665" rpy="0 0 0"/><geometry><box size="0.0095 0.038 0.0095"/></geometry><material name="features"/></visual>
    <keypoint name="face_centre" xyz="0.095 0 0.1045"/>
  </link>
  <joint name="neck_yaw" type="revolute"><parent link="neck"/><child link="head"/><origin xyz="0 0 0.133" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6981" upper="0.6981" effort="10" velocity="5"/></joint>
  <link name="hair">
    <visual><origin xyz="-0.0333 0 0.1425" rpy="0 0 0"/><geometry><sphere radius="0.095"/></geometry><material name="hair"/></visual>
  </link>
  <joint name="hair_fix" type="fixed"><parent link="head"/><child link="hair"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="left_shoulder_a">
  </link>
  <link name="left_shoulder_b">
  </link>
  <link name="left_upper_arm">
    <visual><origin xyz="0 0 -0.133" rpy="0 0 0"/><geometry><cylinder radius="0.0427" length="0.266"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0475"/></geometry><material name="shirt"/></visual>
    <keypoint name="left_shoulder" xyz="0 0 0"/>
  </link>
  <link name="left_forearm">
    <visual><origin xyz="0 0 -0.114" rpy="0 0 0"/><geometry><cylinder radius="0.0342" length="0.2185"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.038"/></geometry><material name="shirt"/></visual>
    <keypoint name="left_elbow" xyz="0 0 0"/>
  </link>
  <link name="left_wrist_a">
  </link>
  <link name="left_palm">
    <visual><origin xyz="0 0 -0.0475" rpy="0 0 0"/><geometry><box size="0.0712 0.0285 0.095"/></geometry><material name="skin"/></visual>
    <keypoint name="left_wrist" xyz="0 0 0"/>
    <keypoint name="left_hand_centre" xyz="0 0 -0.0475"/>
  </link>
  <link name="left_fingers">
    <visual><origin xyz="0 0 -0.0356" rpy="0 0 0"/><geometry><box size="0.0684 0.0209 0.0712"/></geometry><material name="skin"/></visual>
    <keypoint name="left_fingertips" xyz="0 0 -0.0712"/>
  </link>
  <link name="left_thumb">
    <visual><origin xyz="0 0 -0.0238" rpy="0 0 0"/><geometry><cylinder radius="0.0104" length="0.0475"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="left_shoulder_flex" type="revolute"><parent link="torso"/><child link="left_shoulder_a"/><origin xyz="0 0.19 0.437" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.6981" upper="2.0944" effort="10" velocity="5"/></joint>
  <joint name="left_shoulder_abd" type="revolute"><parent link="left_shoulder_a"/><child link="left_shoulder_b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="1.5708" effort="10" velocity="5"/></joint>
  <joint name="left_shoulder_rot" type="revolute"><parent link="left_shoulder_b"/><child link="left_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.3963" upper="1.3963" effort="10" velocity="5"/></joint>
  <joint name="left_elbow" type="revolute"><parent link="left_upper_arm"/><child link="left_forearm"/><origin xyz="0 0 -0.266" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5307" effort="10" velocity="5"/></joint>
  <joint name="left_wrist_flex" type="revolute"><parent link="left_forearm"/><child link="left_wrist_a"/><origin xyz="0 0 -0.2375" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2217" upper="1.2217" effort="10" velocity="5"/></joint>
  <joint name="left_wrist_dev" type="revolute"><parent link="left_wrist_a"/><child link="left_palm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="0.5236" effort="10" velocity="5"/></joint>
  <joint name="left_finger_flex" type="revolute"><parent link="left_palm"/><child link="left_fingers"/><origin xyz="0 0 -0.095" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="1.6581" effort="10" velocity="5"/></joint>
  <joint name="left_thumb_flex" type="revolute"><parent link="left_palm"/><child link="left_thumb"/><origin xyz="0.0285 -0.0095 -0.0285" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.1745" upper="1.0472" effort="10" velocity="5"/></joint>
  <link name="right_shoulder_a">
  </link>
  <link name="right_shoulder_b">
  </link>
  <link name="right_upper_arm">
    <visual><origin xyz="0 0 -0.133" rpy="0 0 0"/><geometry><cylinder radius="0.0427" length="0.266"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0475"/></geometry><material name="shirt"/></visual>
    <keypoint name="right_shoulder" xyz="0 0 0"/>
  </link>
  <link name="right_forearm">
    <visual><origin xyz="0 0 -0.114" rpy="0 0 0"/><geometry><cylinder radius="0.0342" length="0.2185"/></geometry><material name="shirt"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.038"/></geometry><material name="shirt"/></visual>
    <keypoint name="right_elbow" xyz="0 0 0"/>
  </link>
  <link name="right_wrist_a">
  </link>
  <link name="right_palm">
    <visual><origin xyz="0 0 -0.0475" rpy="0 0 0"/><geometry><box size="0.0712 0.0285 0.095"/></geometry><material name="skin"/></visual>
    <keypoint name="right_wrist" xyz="0 0 0"/>
    <keypoint name="right_hand_centre" xyz="0 0 -0.0475"/>
  </link>
  <link name="right_fingers">
    <visual><origin xyz="0 0 -0.0356" rpy="0 0 0"/><geometry><box size="0.0684 0.0209 0.0712"/></geometry><material name="skin"/></visual>
    <keypoint name="right_fingertips" xyz="0 0 -0.0712"/>
  </link>
  <link name="right_thumb">
    <visual><origin xyz="0 0 -0.0238" rpy="0 0 0"/><geometry><cylinder radius="0.0104" length="0.0475"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="right_shoulder_flex" type="revolute"><parent link="torso"/><child link="right_shoulder_a"/><origin xyz="0 -0.19 0.437" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.6981" upper="2.0944" effort="10" velocity="5"/></joint>
  <joint name="right_shoulder_abd" type="revolute"><parent link="right_shoulder_a"/><child link="right_shoulder_b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-0.5236" upper="1.5708" effort="10" velocity="5"/></joint>
  <joint name="right_shoulder_rot" type="revolute"><parent link="right_shoulder_b"/><child link="right_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/><limit lower="-1.3963" upper="1.3963" effort="10" velocity="5"/></joint>
  <joint name="right_elbow" type="revolute"><parent link="right_upper_arm"/><child link="right_forearm"/><origin xyz="0 0 -0.266" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5307" effort="10" velocity="5"/></joint>
  <joint name="right_wrist_flex" type="revolute"><parent link="right_forearm"/><child link="right_wrist_a"/><origin xyz="0 0 -0.2375" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2217" upper="1.2217" effort="10" velocity="5"/></joint>
  <joint name="right_wrist_dev" type="revolute"><parent link="right_wrist_a"/><child link="right_palm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5236" upper="0.5236" effort="10" velocity="5"/></joint>
  <joint name="right_finger_flex" type="revolute"><parent link="right_palm"/><child link="right_fingers"/><origin xyz="0 0 -0.095" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.6581" effort="10" velocity="5"/></joint>
  <joint name="right_thumb_flex" type="revolute"><parent link="right_palm"/><child link="right_thumb"/><origin xyz="0.0285 0.0095 -0.0285" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.1745" upper="1.0472" effort="10" velocity="5"/></joint>
</robot>

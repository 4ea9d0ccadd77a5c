<?xml version="1.0"?>
<robot name="panda_dual">
  <link name="world">
  </link>
  <link name="stand">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="0.08" iyy="0.08" izz="0.08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.4" rpy="0 0 0"/>
      <geometry>
        <box size="0.30 0.90 0.80"/>
      </geometry>
    </collision>
  </link>
  <joint name="stand_joint" type="fixed">
    <parent link="world"/>
    <child link="stand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="left_link0">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2.92"/>
      <inertia ixx="0.00584" iyy="0.00584" izz="0.00584" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="-0.075 0 0.06" rpy="0 1.57079632679 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_base" type="fixed">
    <parent link="stand"/>
    <child link="left_link0"/>
    <origin xyz="0 0.3 0.8" rpy="0 0 0"/>
  </joint>
  <link name="left_arm_mount">
  </link>
  <joint name="left_arm_mount_joint" type="fixed">
    <parent link="left_link0"/>
    <child link="left_arm_mount"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="left_link1">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="4.97"/>
      <inertia ixx="0.00994" iyy="0.00994" izz="0.00994" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1915" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.283"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_1" type="revolute">
    <parent link="left_link0"/>
    <child link="left_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.175" effort="100"/>
  </joint>
  <link name="left_link2">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0013" iyy="0.0013" izz="0.0013" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_2" type="revolute">
    <parent link="left_link1"/>
    <child link="left_link2"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.76280000" upper="1.76280000" velocity="2.175" effort="100"/>
  </joint>
  <link name="left_link3">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="3.23"/>
      <inertia ixx="0.00646" iyy="0.00646" izz="0.00646" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.145" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.15"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_3" type="revolute">
    <parent link="left_link2"/>
    <child link="left_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.175" effort="100"/>
  </joint>
  <link name="left_link4">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="3.59"/>
      <inertia ixx="0.00718" iyy="0.00718" izz="0.00718" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_4" type="revolute">
    <parent link="left_link3"/>
    <child link="left_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.07180000" upper="-0.06980000" velocity="2.175" effort="100"/>
  </joint>
  <link name="left_link5">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.23"/>
      <inertia ixx="0.00246" iyy="0.00246" izz="0.00246" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.26" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.1"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0.08 -0.13" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_5" type="revolute">
    <parent link="left_link4"/>
    <child link="left_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.61" effort="100"/>
  </joint>
  <link name="left_link6">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.67"/>
      <inertia ixx="0.00334" iyy="0.00334" izz="0.00334" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_6" type="revolute">
    <parent link="left_link5"/>
    <child link="left_link6"/>
    <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.01750000" upper="3.75250000" velocity="2.61" effort="100"/>
  </joint>
  <link name="left_link7">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.74"/>
      <inertia ixx="0.00148" iyy="0.00148" izz="0.00148" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.14"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.0424264068712 0.0424264068712 0.082" rpy="-0.785398163397 1.57079632679 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_arm_7" type="revolute">
    <parent link="left_link6"/>
    <child link="left_link7"/>
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.61" effort="100"/>
  </joint>
  <link name="left_hand">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.00146" iyy="0.00146" izz="0.00146" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0292" rpy="0 0 0"/>
      <geometry>
        <box size="0.06 0.20 0.0584"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_hand_joint" type="fixed">
    <parent link="left_link7"/>
    <child link="left_hand"/>
    <origin xyz="0 0 0.107" rpy="0 0 -0.785398163397"/>
  </joint>
  <link name="left_finger_1_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_finger_1" type="prismatic">
    <parent link="left_hand"/>
    <child link="left_finger_1_link"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.00000000" upper="0.04000000" velocity="0.2" effort="100"/>
  </joint>
  <link name="left_finger_2_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_finger_2" type="prismatic">
    <parent link="left_hand"/>
    <child link="left_finger_2_link"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.00000000" upper="0.04000000" velocity="0.2" effort="100"/>
  </joint>
  <link name="left_tcp">
  </link>
  <joint name="left_tcp_joint" type="fixed">
    <parent link="left_hand"/>
    <child link="left_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
  <link name="right_link0">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2.92"/>
      <inertia ixx="0.00584" iyy="0.00584" izz="0.00584" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="-0.075 0 0.06" rpy="0 1.57079632679 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_base" type="fixed">
    <parent link="stand"/>
    <child link="right_link0"/>
    <origin xyz="0 -0.3 0.8" rpy="0 0 0"/>
  </joint>
  <link name="right_arm_mount">
  </link>
  <joint name="right_arm_mount_joint" type="fixed">
    <parent link="right_link0"/>
    <child link="right_arm_mount"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="right_link1">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="4.97"/>
      <inertia ixx="0.00994" iyy="0.00994" izz="0.00994" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1915" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.283"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_1" type="revolute">
    <parent link="right_link0"/>
    <child link="right_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.175" effort="100"/>
  </joint>
  <link name="right_link2">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0013" iyy="0.0013" izz="0.0013" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_2" type="revolute">
    <parent link="right_link1"/>
    <child link="right_link2"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.76280000" upper="1.76280000" velocity="2.175" effort="100"/>
  </joint>
  <link name="right_link3">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="3.23"/>
      <inertia ixx="0.00646" iyy="0.00646" izz="0.00646" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.145" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.15"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_3" type="revolute">
    <parent link="right_link2"/>
    <child link="right_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.175" effort="100"/>
  </joint>
  <link name="right_link4">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="3.59"/>
      <inertia ixx="0.00718" iyy="0.00718" izz="0.00718" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_4" type="revolute">
    <parent link="right_link3"/>
    <child link="right_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.07180000" upper="-0.06980000" velocity="2.175" effort="100"/>
  </joint>
  <link name="right_link5">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.23"/>
      <inertia ixx="0.00246" iyy="0.00246" izz="0.00246" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.26" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.1"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0.08 -0.13" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_5" type="revolute">
    <parent link="right_link4"/>
    <child link="right_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.61" effort="100"/>
  </joint>
  <link name="right_link6">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.67"/>
      <inertia ixx="0.00334" iyy="0.00334" izz="0.00334" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_6" type="revolute">
    <parent link="right_link5"/>
    <child link="right_link6"/>
    <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.01750000" upper="3.75250000" velocity="2.61" effort="100"/>
  </joint>
  <link name="right_link7">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.74"/>
      <inertia ixx="0.00148" iyy="0.00148" izz="0.00148" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.14"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.0424264068712 0.0424264068712 0.082" rpy="-0.785398163397 1.57079632679 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_arm_7" type="revolute">
    <parent link="right_link6"/>
    <child link="right_link7"/>
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.89730000" upper="2.89730000" velocity="2.61" effort="100"/>
  </joint>
  <link name="right_hand">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.00146" iyy="0.00146" izz="0.00146" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0292" rpy="0 0 0"/>
      <geometry>
        <box size="0.06 0.20 0.0584"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_hand_joint" type="fixed">
    <parent link="right_link7"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.107" rpy="0 0 -0.785398163397"/>
  </joint>
  <link name="right_finger_1_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_finger_1" type="prismatic">
    <parent link="right_hand"/>
    <child link="right_finger_1_link"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.00000000" upper="0.04000000" velocity="0.2" effort="100"/>
  </joint>
  <link name="right_finger_2_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_finger_2" type="prismatic">
    <parent link="right_hand"/>
    <child link="right_finger_2_link"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.00000000" upper="0.04000000" velocity="0.2" effort="100"/>
  </joint>
  <link name="right_tcp">
  </link>
  <joint name="right_tcp_joint" type="fixed">
    <parent link="right_hand"/>
    <child link="right_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
</robot>

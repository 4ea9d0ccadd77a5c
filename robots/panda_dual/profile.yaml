# Two Franka Emika Panda arms on a fixed stand: what the code needs beyond the URDF.
# Sources as in generate_urdf.py: [FE] Franka's robot and interface specifications,
# [EST] our estimate with its reason.
name: panda_dual
urdf: panda_dual.urdf
description: "Two Franka Emika Panda arms (7 DOF, parallel grippers) on a fixed stand"

groups:
  left_arm: [left_arm_1, left_arm_2, left_arm_3, left_arm_4, left_arm_5, left_arm_6, left_arm_7]
  right_arm: [right_arm_1, right_arm_2, right_arm_3, right_arm_4, right_arm_5, right_arm_6, right_arm_7]
  left_hand: [left_finger_1, left_finger_2]
  right_hand: [right_finger_1, right_finger_2]

# The Panda has offsets at the elbow and the wrist (not shoulder-elbow-wrist): IK is the
# compiled damped least squares with restarts (robots/dls_kernel.py).
arms:
  left:
    group: left_arm
    hand: left_hand
    mount: left_arm_mount
    tcp: left_tcp
    hand_links: [left_link7, left_hand, left_finger_1_link, left_finger_2_link]
    ik: dls
    hand_shapes: {box: cube}
  right:
    group: right_arm
    hand: right_hand
    mount: right_arm_mount
    tcp: right_tcp
    hand_links: [right_link7, right_hand, right_finger_1_link, right_finger_2_link]
    ik: dls
    hand_shapes: {box: cube}

limits:
  # [FE] per joint (the URDF carries the velocity limits); fingers [EST] gentle
  acceleration_rad_s2:
    left_arm: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
    right_arm: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
    default: 1.0
  jerk_rad_s3:
    left_arm: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]
    right_arm: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]
    default: 10.0
  # [OURS] executed motion of tasks/panda/logo.task over its rest-to-rest bound with the continuous timing
  # (bimanual bench motion, 2026-12-18): plan-task's time model multiplies the bound by it
  motion_over_bound: 1.15
  # [OURS] plan-task's pairing charges a step that leaves an empty hand in the shared band this much
  # (the step after it cannot run in parallel): Justin's 1.8 s. Scaled to the Panda's ~3x shorter
  # motions (0.6 s) the pairing was no better on bench plan-task's 20 Panda goals (the same goals
  # side by side, 2026-12-22: 10.7 % shorter than the baseline against 11.7 %; 4 goals ran longer, 3 shorter)
  band_exit_s: 1.8

collision:
  # The virtual wall between the arms, for scenes that state none: the mid-plane wherever the two
  # arms can meet -- each reaches 0.855 m from its shoulder (link 2, 1.13 m up, bases 0.30 m either
  # side), behind its base as well as over the table: x -0.95..0.95, z 0.20..2.10 [m]. (Justin's
  # thesis wall, x 0.35..1.05, z 0.77..1.42, left the elbows -- 0.17 m behind the bases at `ready`
  # -- free to meet: a parallel `home` of a plan-task script collided left_link4 <-> right_link4.)
  wall: {center: [0.0, 0.0, 1.15], size: [1.90, 0.004, 1.90]}
  padding_m: 0.01
  cylinders_as_capsules: true
  # The links carry Franka's coarse self-collision capsules (generate_urdf.py, [SC]); as in the
  # Panda's own self-collision matrix (MoveIt's panda_moveit_config, config/arm.xacro and
  # hand.xacro: which of those capsules are checked against which), an arm's bodies are checked
  # against each other only where the real arm can meet itself: links 0-2 against links 5-7,
  # link 3 against link 7, the hand and its fingers against links 0-3. Every other pair of an
  # arm's own bodies is left out (the capsules of such neighbours overlap where the links' real
  # shapes leave room, e.g. links 1 and 3 with the upper arm level); the other arm, the stand
  # (but its own base) and the scene are checked against everything.
  disabled_pairs:
    - [left_link0, left_link2]
    - [left_link0, left_link3]
    - [left_link0, left_link4]
    - [left_link1, left_link3]
    - [left_link1, left_link4]
    - [left_link2, left_link4]
    - [left_link3, left_link5]
    - [left_link3, left_link6]
    - [left_link4, left_link6]
    - [left_link4, left_link7]
    - [left_link4, left_hand]
    - [left_link4, left_finger_1_link]
    - [left_link4, left_finger_2_link]
    - [left_link5, left_link7]
    - [left_link5, left_hand]
    - [left_link5, left_finger_1_link]
    - [left_link5, left_finger_2_link]
    - [left_link6, left_hand]
    - [left_link6, left_finger_1_link]
    - [left_link6, left_finger_2_link]
    - [left_link7, left_finger_1_link]
    - [left_link7, left_finger_2_link]
    - [left_finger_1_link, left_finger_2_link]
    - [right_link0, right_link2]
    - [right_link0, right_link3]
    - [right_link0, right_link4]
    - [right_link1, right_link3]
    - [right_link1, right_link4]
    - [right_link2, right_link4]
    - [right_link3, right_link5]
    - [right_link3, right_link6]
    - [right_link4, right_link6]
    - [right_link4, right_link7]
    - [right_link4, right_hand]
    - [right_link4, right_finger_1_link]
    - [right_link4, right_finger_2_link]
    - [right_link5, right_link7]
    - [right_link5, right_hand]
    - [right_link5, right_finger_1_link]
    - [right_link5, right_finger_2_link]
    - [right_link6, right_hand]
    - [right_link6, right_finger_1_link]
    - [right_link6, right_finger_2_link]
    - [right_link7, right_finger_1_link]
    - [right_link7, right_finger_2_link]
    - [right_finger_1_link, right_finger_2_link]
    - [stand, left_link0]
    - [stand, right_link0]

hands:
  # Finger positions [m] (prismatic joints: metres, not degrees).
  left_hand:
    open: [0.04, 0.04]
    closed: [0.0, 0.0]
    cube: [0.03, 0.03]  # a 6 cm cube between the fingers
  right_hand:
    open: [0.04, 0.04]
    closed: [0.0, 0.0]
    cube: [0.03, 0.03]

configurations:
  ready:  # [FE] the arm's ready pose, hand open, pointing down
    left_arm: [0, -45, 0, -135, 0, 90, 45]
    right_arm: [0, -45, 0, -135, 0, 90, 45]
    left_hand: open
    right_hand: open

# [EST] The TCP sits between the fingertips (0.1034 m in front of the flange [FE]); a top
# grasp of a 6 cm cube holds it 0.035 m above its bottom, the fingertips 5 mm lower.
grasp_heights_m:
  cube: 0.035
# The parallel gripper takes a box square to a pair of its faces: every 90 deg about the
# vertical, never across a diagonal (a 6 cm cube is 8.5 cm across, the fingers open 8 cm).
grasp_yaw_step_deg:
  cube: 90

# What physics (bimanual run --sim physics, robots/mjcf.py) needs beyond the URDF's inertials.
# [MJ] MuJoCo Menagerie's Panda (position servos tuned to Franka's joint controller),
# [FE] Franka's hand data sheet, [EST] our estimate with its reason.
physics:
  # [MJ] kp per joint [N m/rad]; fingers [EST] 2,000 N/m, force-limited below
  stiffness:
    left_arm: [4500, 4500, 3500, 3500, 2000, 2000, 2000]
    right_arm: [4500, 4500, 3500, 3500, 2000, 2000, 2000]
    left_hand: 2000
    right_hand: 2000
  damping_ratio: 1.0  # critically damped (kv from the joint's inertia at the start)
  # [MJ] armature 0.1 kg m^2 on the arm joints; fingers [EST] 0.01 kg
  armature: {default: 0.1, left_hand: 0.01, right_hand: 0.01}
  # [MJ] torque limits 87 N m (joints 1-4), 12 N m (5-7); [FE] 70 N continuous grip: 35 N a finger
  force_limit:
    left_arm: [87, 87, 87, 87, 12, 12, 12]
    right_arm: [87, 87, 87, 87, 12, 12, 12]
    left_hand: 35
    right_hand: 35
  # a grab closes each finger until it touches the object, then commands it 1 cm further [m]:
  # each finger presses with 2,000 N/m x 0.01 m = 20 N
  squeeze: {left_hand: 0.01, right_hand: 0.01}

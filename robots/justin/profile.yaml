# Rollin' Justin's upper body: what the code needs beyond the URDF.
# Sources as in generate_urdf.py: [T] thesis (tables cited by number), [IAI] the IAI
# URDF's numbers, [H2] DLR Hand II data sheet, [EST] our estimate with its reason.
name: justin
urdf: justin.urdf
description: "Rollin' Justin upper body (fixed base): torso 4, 2 x LWR III 7-DOF, 2 x DLR Hand II, head 2"

groups:
  torso: [torso_1, torso_2, torso_3, torso_4]
  head: [head_pan, head_tilt]
  left_arm: [left_arm_1, left_arm_2, left_arm_3, left_arm_4, left_arm_5, left_arm_6, left_arm_7]
  right_arm: [right_arm_1, right_arm_2, right_arm_3, right_arm_4, right_arm_5, right_arm_6, right_arm_7]
  left_hand: [left_f1_0, left_f1_1, left_f1_2, left_f2_0, left_f2_1, left_f2_2,
              left_f3_0, left_f3_1, left_f3_2, left_f4_0, left_f4_1, left_f4_2]
  right_hand: [right_f1_0, right_f1_1, right_f1_2, right_f2_0, right_f2_1, right_f2_2,
               right_f3_0, right_f3_1, right_f3_2, right_f4_0, right_f4_1, right_f4_2]

# The two arms the executor plans for. `mount` is the frame the arm's IK works in
# (the torso is held fixed during arm IK); `ik: srs` selects the analytical
# shoulder-elbow-wrist solver, anything else falls back to damped least squares.
# `hand_shapes`: the hand configuration (under `hands:`) a grasp of each object shape
# closes to; `open` and `closed` are the configurations of those names.
arms:
  left:
    group: left_arm
    hand: left_hand
    mount: left_arm_mount
    tcp: left_tcp
    hand_links: [left_arm_link7, left_palm, left_f1_link1, left_f1_link2, left_f2_link1, left_f2_link2,
                 left_f3_link1, left_f3_link2, left_f4_link1, left_f4_link2]
    ik: srs
    hand_shapes: {box: cube3}
  right:
    group: right_arm
    hand: right_hand
    mount: right_arm_mount
    tcp: right_tcp
    hand_links: [right_arm_link7, right_palm, right_f1_link1, right_f1_link2, right_f2_link1, right_f2_link2,
                 right_f3_link1, right_f3_link2, right_f4_link1, right_f4_link2]
    ik: srs
    hand_shapes: {box: cube3}

# q_torso_4 = -(q_torso_2 + q_torso_3): the thesis' start configurations all satisfy
# it (table 5.2: 0, 1.19, 44.70, -45.89 deg); it keeps the shoulders level.
couplings:
  - {joint: torso_4, sources: [torso_2, torso_3], gain: -1.0}

limits:
  # [T] 1.5708 rad/s on every arm joint; the URDF carries the per-joint values.
  # [EST] acceleration: 90 deg/s reached in 0.5 s, the LWR III's gentle default
  # (thesis 6.2 asks for no large accelerations); jerk: that acceleration in 0.1 s.
  acceleration_rad_s2: 3.1416
  jerk_rad_s3: 31.416
  # [OURS] executed motion of tasks/dlr_logo.task over its rest-to-rest bound with the continuous timing
  # (bimanual bench motion, 2026-12-18): plan-task's time model multiplies the bound by it
  motion_over_bound: 1.43
  # [OURS] plan-task's pairing charges a step that leaves an empty hand in the shared band this much:
  # the step after it runs joint, not parallel -- 1.8 s longer than predicted on the DLR logo (step 10
  # of an early plan: 4.07 s against 2.3 s)
  band_exit_s: 1.8

collision:
  # The virtual wall between the arms, for scenes that state none: parallel steps plan each arm with
  # it, so it spans the mid-plane wherever the arms reach (their links over random configurations:
  # x -0.74..1.34, z 0.58..2.55 m). The thesis' wall (5.2.1.1: 0.65 x 0.004 x 0.7 m on the table,
  # x 0.35..1.05, z 0.77..1.42), which tasks/scenes/dlr_logo.yaml and cubes_22.yaml keep, can be
  # passed over: of the random configurations free of it, 8 % have a link across the mid-plane.
  wall: {center: [0.30, 0.0, 1.55], size: [2.20, 0.004, 2.10]}
  # Our counterpart of the thesis' hulls scaled by 1.2 (A.1): a 0.065 m LWR link
  # radius scaled by 1.2 grows by 0.013 m; we add 0.01 m to every body.
  padding_m: 0.01
  # The URDF holds the arm links as cylinders (URDF has no capsule); the LWR's
  # links are rounded, so the collision model uses capsules of the same size.
  cylinders_as_capsules: true
  # Pairs never checked besides parent/child links (the thesis' <adjacent> tags,
  # A.1): bodies that touch by construction.
  disabled_pairs:
    - [left_arm_link5, left_arm_link7]  # A.1: <adjacent>rightarm5 rightarm7</adjacent>
    - [right_arm_link5, right_arm_link7]
    - [torso_link3, left_arm_link2]
    - [torso_link3, right_arm_link2]
    - [torso_link4, left_arm_link2]
    - [torso_link4, right_arm_link2]
    - [torso_link2, torso_link4]
    - [base_link, torso_link2]
    - [head_link2, torso_link4]

hands:
  # Per finger (thumb f1, fore f2, middle f3, ring f4): abduction, proximal, distal [deg].
  left_hand:
    open: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    closed: [0, 60, 60, 0, 60, 60, 0, 60, 60, 0, 60, 60]
    cube3: [12.03, 12.43, 0.00, 0.00, 36.15, 0.00, 0.00, 36.15, 0.00, 0.00, 71.96, 81.02]  # [T] table 5.2
  right_hand:
    open: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    closed: [0, 60, 60, 0, 60, 60, 0, 60, 60, 0, 60, 60]
    cube3: [-12.03, 10.37, 0.00, 0.00, 30.86, 0.00, 0.00, 34.68, 0.00, 0.00, 71.96, 81.02]  # [T] table 5.2

# Named whole-robot configurations [deg]; a hand may name one of its configurations.
configurations:
  table_4_1:  # [T] table 4.1, one-arm table scenarios
    torso: [0.00, -48.85, 77.17, -28.32]
    right_arm: [-12.42, -62.37, -3.07, 93.29, 56.90, -3.89, 12.62]
    left_arm: [-24.37, -89.88, 5.01, 90.00, 35.00, -9.96, 39.98]
    right_hand: open
    left_hand: open
    head: [0.00, 13.00]
  shelf_4_6:  # [T] table 4.6; torso q3 = 0 lies below [IAI]'s 10 deg limit: the thesis wins
    torso: [0.00, 14.32, 0.00, -14.32]
    right_arm: [-33.67, -73.67, -0.296, 58.11, 13.02, -23.49, 12.62]
    left_arm: [-24.37, -89.88, 5.01, 90.00, 35.00, -9.96, 39.98]
    right_hand: open
    left_hand: open
    head: [0.00, 0.00]
  cubes_5_2:  # [T] table 5.2, two-arm cube scenarios
    torso: [0.00, 1.19, 44.70, -45.89]
    right_arm: [-12.42, -62.37, -3.07, 93.28, 56.90, -3.89, 12.62]
    left_arm: [-12.42, -62.37, -3.07, 93.28, 56.90, -3.89, 12.62]
    right_hand: cube3
    left_hand: cube3
    head: [0.00, 33.97]
  crossing_5_5:  # [T] table 5.5 (arms), the rest from table 5.2; the hands hover at
    # the cubes' grasp poses (A.2/A.3), so they are open here instead of table 5.2's cube3
    torso: [0.00, 1.19, 44.70, -45.89]
    right_arm: [-53.76, -54.77, -3.07, 73.18, -35.04, -31.65, 8.83]
    left_arm: [-49.75, -47.15, -22.31, 71.22, -29.72, -24.01, -7.80]
    right_hand: open
    left_hand: open
    head: [0.00, 33.97]

# What physics (bimanual run --sim physics, robots/mjcf.py) needs beyond the URDF's inertials.
# Sources: [C] ../shared/research/justin-compliance.md (the facts sheet; its sources S1-S7),
# [T] the thesis, [H2] DLR Hand II data sheet, [EST] our estimate with its reason.
physics:
  # A position servo per joint whose gain is the joint's stiffness: a linear spring
  # between command and joint, the thesis' compliance model (6.1.2) [N m/rad].
  #  * torso_4 (the passive chest joint, coupled q4 = -(q2 + q3)): 6,440 [C 4.3]: the
  #    2020 calibration (6,450) and the thesis' "up to 3 cm" give the same value.
  #  * torso_1..3 and the head: 100,000, i.e. rigid: the thesis names joint 4 alone
  #    ("model A" of [C 6]); 100 N m then tilts a joint by 0.06 deg. Agile Justin's hip
  #    (8,900, [C 4.2]) would add ~28 mm with the arms forward, which the thesis' 3 cm
  #    leaves no room for -- the robot of 2020 is not the robot of 2010 [C 4.3].
  #  * arms 1-5: the 2020 refit (right arm) scaled to the thesis' "several millimetres"
  #    of arm sag: k = k_2020 / 0.18 [C 4.3]; arms 6, 7 (not calibrated; they carry the
  #    hand's ~2 N m): arm 5's value.
  #  * fingers [EST]: 20 N m/rad, force-limited below; a grip holds by friction alone.
  stiffness:
    torso: [100000, 100000, 100000, 6440]
    head: 100000
    left_arm: [17900, 13700, 13300, 13700, 8600, 8600, 8600]
    right_arm: [17900, 13700, 13300, 13700, 8600, 8600, 8600]
    left_hand: 20
    right_hand: 20
  # kv = 2 * ratio * sqrt(k * (M_ii + armature)) at the start configuration: critically damped
  damping_ratio: 1.0
  # [EST] reflected rotor inertia [kg m^2]: 0.1 on torso and arm joints (MuJoCo's Panda
  # model uses the same; it keeps a 2 ms step stable with these stiffnesses), 0.001 on the fingers
  armature: {default: 0.1, left_hand: 0.001, right_hand: 0.001}
  # [H2] 30 N at the fingertip, 0.155 m from a finger's base joint: 4.5 N m per finger joint
  force_limit: {left_hand: 4.5, right_hand: 4.5}
  # a grab closes each finger until it touches the object, then commands it further [deg]:
  # the thumb (f1) opposes three fingers, so it is commanded 3 x as far -- 7.5 deg, 20 N m/rad
  # x 0.131 rad = 2.6 N m, ~17 N at its tip -- against 2.5 deg (~6 N) each: the forces balance
  # and the object stays where the hand closed on it
  squeeze:
    left_hand: [0, 7.5, 7.5, 0, 2.5, 2.5, 0, 2.5, 2.5, 0, 2.5, 2.5]
    right_hand: [0, 7.5, 7.5, 0, 2.5, 2.5, 0, 2.5, 2.5, 0, 2.5, 2.5]
  # [EST] In physics a top grasp of a 6 cm cube holds the TCP 0.085 m above its bottom: the
  # straight fingers (0.055 m past the TCP) then close on its upper half, their padded tips
  # 2 cm above the table (a grasp tilted by 25 deg for reach keeps them clear; at 0.08 m the
  # far cubes 6, 8 and 18 have none). A.2/A.3's 0.10 m (the object type's default, which the
  # kinematic simulator keeps) leaves the fingers 1.5 cm of the cube's top edge: a grip that
  # physics shows slipping out within a carry.
  grasp_heights_m:
    cube: 0.085
    tray: 0.08

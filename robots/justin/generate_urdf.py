"""Generate ``justin.urdf``: our own model of Rollin' Justin's upper body.

Run ``python robots/justin/generate_urdf.py`` after changing a number here; the
generated URDF is committed so that loading the robot needs no code execution.

Sources (no file or mesh is copied, only numbers):

* [T]  the 2010 thesis this project grows from, appendix A.1 (OpenRAVE XML of the
       right LWR III arm: joint axes, link offsets, limits, 90 deg/s).
* [DH] DLR's nominal DH table for Justin (dlr-alr/dlr-elastic-calibration,
       _pages/robot.md): torso links 0.30 m / 0.30 m, arm 0.40 m / 0.39 m.
* [IAI] the IAI Rollin' Justin URDF (code-iai/iai_robots): torso heights and
       limits, arm mounts in the torso4 frame, head mount, palm offset, masses.
* [H2] DLR Hand II data sheet: 4 identical fingers, 3 DOF each, phalanges
       75 / 40 / 40 mm, whole hand ~1.8 kg.
* [EST] our estimate where no public figure exists.

Frames: world = robot base, x forward, y left, z up.  When the torso coupling
q4 = -(q2 + q3) holds, torso4 is level and (as in [IAI]) its x axis points up,
its y axis forward and its z axis to the robot's left.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from robots.urdf_writer import Urdf, fmt, rpy

HERE = Path(__file__).resolve().parent
DEG = math.pi / 180.0

# --- torso [IAI] -------------------------------------------------------------
# torso1 yaw axis above the base frame [m]: [IAI]'s 0.6939 m above its base link,
# plus 0.12 m [FIT]: with it, table 5.5 holds both wrists ~0.39 m above the cubes
# (z = 0.77), as A.2/A.3 say (0.28 m without), and its open thumbs clear the tables.
BASE_LINK_HEIGHT = 0.12
TORSO_HEIGHT = 0.6939 + BASE_LINK_HEIGHT
TORSO_LINK = 0.30  # torso2->torso3 and torso3->torso4 [m] [DH][IAI]
TORSO_LIMITS_DEG = {
    "torso_1": (-180.0, 180.0),  # [EST] yaw; the base turns too on the real robot
    "torso_2": (-70.0, 30.0),  # [IAI]
    # [IAI] gives 10..134 deg; thesis table 4.6 starts with q3 = 0 deg, and the
    # thesis wins (DESIGN.md), so the lower limit is relaxed to -5 deg.
    "torso_3": (-5.0, 134.0),
    "torso_4": (-90.0, 0.0),  # [IAI]
}
TORSO_MASSES = (4.555, 5.470, 2.925, 5.759)  # [kg] [IAI]
TORSO_VEL = 1.5708  # [rad/s] [EST] same as the arms [T]

# --- arms [T] A.1 -------------------------------------------------------------
SHOULDER_IN_TORSO4 = (0.190, 0.088, 0.256)  # left; right has z negated [T][IAI]
# Right arm1 frame = Rot_y(150 deg) in torso4 [T] A.1: at q = 0 the arm points out
# to the side, 30 deg above the shoulder line. The left arm is its mirror image.
ARM_MOUNT_DEG = 150.0
UPPER_ARM = 0.40  # shoulder -> elbow [m] [T][DH]
WRIST = 0.79  # shoulder -> spherical wrist centre [m] [T] (0.40 + 0.39 [DH])
# Joint axes of the right arm in the arm1 frame at q = 0: A.1's axes (derived from
# its body rotations and every joint's axis 0 0 -1) with the opposite sign, i.e.
# OpenRAVE's angle convention there is the negative of URDF's. Checked against the
# thesis (tests/test_robot_model.py): with these axes, table 5.5's start configuration
# puts each hand where A.2/A.3's cube grasp frames put it -- wrist 0.07 m behind the
# cube, hand axis (0.35, -0.04, -0.94) in the world, both to within 1 cm / 1 deg --
# while the literal signs put the hands of every thesis configuration behind the robot.
RIGHT_AXES = ((0, 0, 1), (0, -1, 0), (0, 0, 1), (-1, 0, 0), (0, 0, 1), (1, 0, 0), (0, 1, 0))
# Joint anchors along the arm (z in the arm1 frame) [m] [T]
ANCHORS = (0.0, 0.0, 0.0, UPPER_ARM, UPPER_ARM, WRIST, WRIST)
ARM_LIMITS_DEG = ((-170, 170), (-120, 120), (-170, 170), (-120, 120), (-170, 170), (-45, 80), (-45, 135))  # [T]
ARM_VEL = 1.5708  # [rad/s] = 90 deg/s [T]
ARM_MASSES = (2.637, 2.326, 2.293, 2.204, 0.701, 1.674, 0.270)  # [kg] [IAI]
# Capsule per arm link: (z_from, z_to, radius) in the arm frame [m] [EST] from the
# LWR III's ~0.13 m link diameter; padding is added by the collision model.
ARM_CAPSULES = (
    None,  # link 1 is the shoulder housing: merged into link 2's capsule
    (0.00, 0.20, 0.065),
    (0.20, 0.40, 0.060),
    (0.40, 0.60, 0.058),
    (0.60, 0.74, 0.055),
    None,  # link 6 is inside the wrist: covered by the hand and link 5
    (0.76, 0.84, 0.055),  # flange / hand adaptor
)

# --- hand [IAI][H2][EST] --------------------------------------------------------
PALM_OFFSET = 0.1011  # palm frame beyond the wrist centre, along the hand axis [m] [IAI]
PALM_MASS = 1.40  # [kg] [IAI]
FINGER_BASE = 0.20  # knuckles beyond the wrist centre [m] [IAI] gives ~0.20-0.24
PHALANGES = (0.075, 0.040, 0.040)  # [m] [H2]
FINGER_MASS = 0.10  # [kg] [H2] (1.8 kg hand - 1.4 kg palm) / 4
FINGER_WIDTH = 0.022  # [m] [EST]
# Finger base positions in the hand frame (x: palm normal, y: across) [m] [EST]:
# the thumb opposes three fingers so that a 90 mm carafe fits between them open and
# a 60 mm cube fits at any yaw (half-diagonal 42 mm < 54 mm - 10 mm padding).
FINGERS = {
    "f1": (0.065, 0.000),  # thumb
    "f2": (-0.065, 0.032),  # forefinger
    "f3": (-0.065, 0.000),  # middle finger
    "f4": (-0.065, -0.032),  # ring finger
}
FINGER_LIMITS_DEG = ((-30, 30), (-10, 90), (0, 90))  # [EST] abduction, proximal, distal
FINGER_VEL = 1.5708  # [rad/s] [EST]
TCP_OFFSET = 0.30  # grasp centre beyond the wrist [m]: [T] A.1's carafe grasp frame holds the object 0.30 m from the wrist

# --- head [IAI] --------------------------------------------------------------------
HEAD_IN_TORSO4 = (0.235, 0.088, 0.0)  # [IAI]
HEAD_LIMITS_DEG = {"head_pan": (-45.0, 45.0), "head_tilt": (-25.0, 45.0)}  # [IAI]
HEAD_MASSES = (0.5, 2.0)  # [kg] [EST]


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _capsule_geom(z0: float, z1: float, r: float):
    return (f'<cylinder radius="{r}" length="{z1 - z0:.6g}"/>', (0, 0, (z0 + z1) / 2), (0, 0, 0))


def _box_geom(size, center):
    return (f'<box size="{fmt(size)}"/>', center, (0, 0, 0))


def _arm(u: Urdf, side: str) -> None:
    sign = 1.0 if side == "left" else -1.0
    sx, sy, sz = SHOULDER_IN_TORSO4
    # Right: Rot_y(150 deg) [T]. Left: the mirror image across the torso's
    # sagittal plane, made right-handed again (see README "Robot model").
    if side == "right":
        R = _rot_y(ARM_MOUNT_DEG * DEG)
        axes = RIGHT_AXES
    else:
        M = np.diag([1.0, 1.0, -1.0])  # mirror z (lateral) of torso4
        R = M @ _rot_y(ARM_MOUNT_DEG * DEG) @ np.diag([1.0, -1.0, 1.0])
        # a_left = -diag(1,-1,1) a_right, so that equal joint values give mirrored poses
        axes = tuple((-a[0], a[1], -a[2]) for a in RIGHT_AXES)
    prev, prev_z = "torso_link4", None
    u.link(f"{side}_arm_mount")
    u.joint(f"{side}_arm_mount_joint", prev, f"{side}_arm_mount", (sx, sy, sign * sz), rpy(R))
    prev, prev_z = f"{side}_arm_mount", 0.0
    for k in range(7):
        name = f"{side}_arm_link{k + 1}"
        cap = ARM_CAPSULES[k]
        geoms = [_capsule_geom(cap[0] - ANCHORS[k], cap[1] - ANCHORS[k], cap[2])] if cap else []
        # [EST] centre of mass halfway along the segment the link spans
        seg_end = ANCHORS[k + 1] if k < 6 else WRIST + 0.05
        com = (0, 0, (seg_end - ANCHORS[k]) / 2)
        u.link(name, ARM_MASSES[k], com, geoms)
        u.joint(f"{side}_arm_{k + 1}", prev, name, (0, 0, ANCHORS[k] - prev_z), axis=axes[k], limit=ARM_LIMITS_DEG[k], vel=ARM_VEL)
        prev, prev_z = name, ANCHORS[k]
    _hand(u, side, prev, WRIST - prev_z)


def _hand(u: Urdf, side: str, parent: str, z0: float) -> None:
    # Palm: a box from the flange to the knuckles [EST], the thesis models hands as boxes.
    palm_len = FINGER_BASE - 0.085
    u.link(f"{side}_palm", PALM_MASS, (0, 0, 0.02), [_box_geom((0.10, 0.095, palm_len), (0, 0, 0.085 - PALM_OFFSET + palm_len / 2))])
    u.joint(f"{side}_palm_joint", parent, f"{side}_palm", (0, 0, z0 + PALM_OFFSET))
    u.link(f"{side}_tcp")
    u.joint(f"{side}_tcp_joint", f"{side}_palm", f"{side}_tcp", (0, 0, TCP_OFFSET - PALM_OFFSET))
    for f, (fx, fy) in FINGERS.items():
        base = (fx, fy, FINGER_BASE - PALM_OFFSET)
        # Fingers close towards the palm axis: the thumb (x > 0) curls to -x, the
        # others to +x. Flexion axis is y, its sign chosen so positive angles close.
        flex = (0, -1, 0) if fx > 0 else (0, 1, 0)
        l0, l1, l2 = (f"{side}_{f}_link{i}" for i in range(3))
        u.link(l0, FINGER_MASS * 0.2)
        u.joint(f"{side}_{f}_0", f"{side}_palm", l0, base, axis=(1, 0, 0), limit=FINGER_LIMITS_DEG[0], vel=FINGER_VEL)
        u.link(
            l1,
            FINGER_MASS * 0.5,
            (0, 0, PHALANGES[0] / 2),
            [_box_geom((FINGER_WIDTH, FINGER_WIDTH, PHALANGES[0]), (0, 0, PHALANGES[0] / 2))],
        )
        u.joint(f"{side}_{f}_1", l0, l1, axis=flex, limit=FINGER_LIMITS_DEG[1], vel=FINGER_VEL)
        tip = PHALANGES[1] + PHALANGES[2]  # the last two joints are coupled 1:1 [H2]: one box
        u.link(l2, FINGER_MASS * 0.3, (0, 0, tip / 2), [_box_geom((FINGER_WIDTH, FINGER_WIDTH, tip), (0, 0, tip / 2))])
        u.joint(f"{side}_{f}_2", l1, l2, (0, 0, PHALANGES[0]), axis=flex, limit=FINGER_LIMITS_DEG[2], vel=FINGER_VEL)


def build() -> str:
    u = Urdf()
    u.link("base_link", 0.0, geoms=[_box_geom((0.50, 0.50, 0.60), (-0.05, 0, 0.30))])  # [EST] mobile base
    u.link("torso_link1", TORSO_MASSES[0], (0, 0, 0.05), [_box_geom((0.22, 0.22, 0.12), (0, 0, -0.03))])
    u.joint("torso_1", "base_link", "torso_link1", (0, 0, TORSO_HEIGHT), axis=(0, 0, 1), limit=TORSO_LIMITS_DEG["torso_1"], vel=TORSO_VEL)
    # Positive torso pitch leans forward: tables 4.1 and 5.2 bend the chest towards
    # the table (table 5.2's torso4 ends 0.22 m in front of the hip).
    u.link("torso_link2", TORSO_MASSES[1], (0, 0, 0.15), [_capsule_geom(0.04, 0.26, 0.10)])
    u.joint("torso_2", "torso_link1", "torso_link2", axis=(0, 1, 0), limit=TORSO_LIMITS_DEG["torso_2"], vel=TORSO_VEL)
    u.link("torso_link3", TORSO_MASSES[2], (0, 0, 0.15), [_capsule_geom(0.05, 0.25, 0.09)])
    u.joint("torso_3", "torso_link2", "torso_link3", (0, 0, TORSO_LINK), axis=(0, 1, 0), limit=TORSO_LIMITS_DEG["torso_3"], vel=TORSO_VEL)
    # torso4 carries the shoulders; its frame is rotated so that x is up, y forward
    # and z left [IAI]. Chest box [EST].
    R4 = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    u.link("torso_link4", TORSO_MASSES[3], (0.10, 0.03, 0), [_box_geom((0.30, 0.22, 0.36), (0.10, 0.0, 0))])
    u.link("torso_link4_pitch")
    u.joint(
        "torso_4", "torso_link3", "torso_link4_pitch", (0, 0, TORSO_LINK), axis=(0, 1, 0), limit=TORSO_LIMITS_DEG["torso_4"], vel=TORSO_VEL
    )
    u.joint("torso_link4_frame", "torso_link4_pitch", "torso_link4", rpy=rpy(R4))
    for side in ("left", "right"):
        _arm(u, side)
    u.link("head_link1", HEAD_MASSES[0])
    u.joint("head_pan", "torso_link4", "head_link1", HEAD_IN_TORSO4, axis=(1, 0, 0), limit=HEAD_LIMITS_DEG["head_pan"], vel=TORSO_VEL)
    u.link("head_link2", HEAD_MASSES[1], (0.12, 0.03, 0), [_box_geom((0.22, 0.18, 0.20), (0.13, 0.03, 0))])
    u.joint("head_tilt", "head_link1", "head_link2", axis=(0, 0, -1), limit=HEAD_LIMITS_DEG["head_tilt"], vel=TORSO_VEL)
    body = "\n".join(u.parts)
    return f'<?xml version="1.0"?>\n<!-- Generated by generate_urdf.py; edit that file, not this one. -->\n<robot name="justin">\n{body}\n</robot>\n'


if __name__ == "__main__":
    (HERE / "justin.urdf").write_text(build())
    print(f"wrote {HERE / 'justin.urdf'}")

"""Generate ``panda_dual.urdf``: two Franka Emika Panda arms on a fixed stand (our own model).

Run ``python robots/panda_dual/generate_urdf.py`` after changing a number here; the
generated URDF is committed so that loading the robot needs no code execution.

Sources (numbers only; no file or mesh is copied):

* [FE]  Franka Emika, "Robot and interface specifications" (Franka Control Interface
        documentation): the arm's kinematics as modified (Craig) DH parameters, joint
        position limits, velocity, acceleration and jerk limits; the hand's flange offset
        (0.107 m), its 45 deg turn about the flange axis, the fingers' stroke (0..0.04 m each)
        and the TCP 0.1034 m in front of the flange.
* [GAZ] C. Gaz et al., "Dynamic identification of the Franka Emika Panda robot with
        retrieval of feasible parameters using penalty-based optimization", IEEE RA-L 2019:
        link masses.
* [EST] our estimate where no public figure exists: capsule radii from the links'
        outer diameter (~0.12 m on links 0-4, ~0.10 m on 5-7), the stand, the hand box.

Frames: world = the stand's footprint centre on the floor, x forward, y left, z up. Each
arm's base (link0) stands on the stand's top, 0.30 m to either side of the mid-plane, its
x axis forward: the two arms reach over a table in front of the stand like Justin's arms.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from robots.urdf_writer import DEG, Urdf, rpy

HERE = Path(__file__).resolve().parent

# [FE] modified DH, one row per joint (a_{i-1} [m], d_i [m], alpha_{i-1} [rad]); then the flange
DH = (
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -math.pi / 2),
    (0.0, 0.316, math.pi / 2),
    (0.0825, 0.0, math.pi / 2),
    (-0.0825, 0.384, -math.pi / 2),
    (0.0, 0.0, math.pi / 2),
    (0.088, 0.0, math.pi / 2),
)
FLANGE = (0.0, 0.107, 0.0)
LIMITS_RAD = (  # [FE]
    (-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
    (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973),
)  # fmt: skip
VELOCITY = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100)  # [rad/s] [FE]
MASSES = (4.97, 0.65, 3.23, 3.59, 1.23, 1.67, 0.74)  # links 1-7 [kg] [GAZ]
LINK0_MASS, HAND_MASS, FINGER_MASS = 2.92, 0.73, 0.015  # [kg] [GAZ], [FE]
# [SC] per link 0-7: capsules (centre in the link frame [m], axis, radius [m], length between the
# caps' centres [m]); link 7's second one is turned by 45 deg about z with the link's own frame
SC_CAPSULES = (
    (((-0.075, 0.0, 0.06), "x", 0.06, 0.03),),
    (((0.0, 0.0, -0.1915), "z", 0.06, 0.283),),
    (((0.0, 0.0, 0.0), "z", 0.06, 0.12),),
    (((0.0, 0.0, -0.145), "z", 0.06, 0.15),),
    (((0.0, 0.0, 0.0), "z", 0.06, 0.12),),
    (((0.0, 0.0, -0.26), "z", 0.06, 0.10), ((0.0, 0.08, -0.13), "z", 0.025, 0.14)),
    (((0.0, 0.0, -0.03), "z", 0.05, 0.08),),
    (((0.0, 0.0, 0.01), "z", 0.04, 0.14), ((0.06 * math.cos(math.pi / 4), 0.06 * math.sin(math.pi / 4), 0.082), "x45", 0.03, 0.01)),
)
HAND_TURN = -math.pi / 4  # [FE] hand frame about the flange axis
TCP_IN_HAND = 0.1034  # [m] [FE]
FINGER_BASE = 0.0584  # [m] [FE] finger joints above the flange
FINGER_STROKE = 0.04  # [m] [FE] each finger
STAND_HEIGHT = 0.80  # [m] [EST] arm bases above the floor, so a 0.77 m table top lies below the hands
ARM_Y = 0.30  # [m] [EST] each base off the mid-plane


def _joint_origin(a: float, d: float, alpha: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """URDF origin of a modified-DH joint: Trans_x(a) Rot_x(alpha) Trans_z(d)."""
    return (a, -d * math.sin(alpha), d * math.cos(alpha)), (alpha, 0.0, 0.0)


def _capsule(centre: tuple[float, float, float], axis: str, r: float, length: float):
    """A cylinder (a capsule in the collision model) along the link frame's ``axis`` (x, z, or
    x turned 45 deg about z)."""
    R = {"z": np.eye(3), "x": pin_rotate_y(math.pi / 2), "x45": rot_z(math.pi / 4) @ pin_rotate_y(math.pi / 2)}[axis]
    return (f'<cylinder radius="{r}" length="{length:.6g}"/>', centre, rpy(R))


def pin_rotate_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _arm(u: Urdf, side: str, y: float) -> None:
    p = f"{side}_"
    rows = [*DH, FLANGE]
    u.link(f"{p}link0", LINK0_MASS, geoms=[_capsule(*c) for c in SC_CAPSULES[0]])
    u.joint(f"{p}base", "stand", f"{p}link0", xyz=(0.0, y, STAND_HEIGHT))
    u.link(f"{p}arm_mount")  # the arm's IK frame: its base
    u.joint(f"{p}arm_mount_joint", f"{p}link0", f"{p}arm_mount")
    for i in range(7):
        xyz, rot = _joint_origin(*rows[i])
        u.link(f"{p}link{i + 1}", MASSES[i], geoms=[_capsule(*c) for c in SC_CAPSULES[i + 1]])
        lo, hi = LIMITS_RAD[i]
        parent = f"{p}link{i}"
        u.joint(f"{p}arm_{i + 1}", parent, f"{p}link{i + 1}", xyz=xyz, rpy=rot, axis=(0, 0, 1), limit=(lo / DEG, hi / DEG), vel=VELOCITY[i])
    # flange, hand (a box), two fingers, the TCP
    xyz, rot = _joint_origin(*FLANGE)
    u.link(f"{p}hand", HAND_MASS, geoms=[(f'<box size="0.06 0.20 {FINGER_BASE:.4g}"/>', (0, 0, FINGER_BASE / 2), (0, 0, 0))])
    u.joint(f"{p}hand_joint", f"{p}link7", f"{p}hand", xyz=xyz, rpy=(rot[0], 0.0, HAND_TURN))
    for k, sign in ((1, 1.0), (2, -1.0)):
        u.link(f"{p}finger_{k}_link", FINGER_MASS, geoms=[('<box size="0.02 0.02 0.05"/>', (0, sign * 0.01, 0.025), (0, 0, 0))])
        u.joint(f"{p}finger_{k}", f"{p}hand", f"{p}finger_{k}_link", xyz=(0, 0, FINGER_BASE), axis=(0, sign, 0),
                limit=(0.0, FINGER_STROKE / DEG), vel=0.2, kind="prismatic")  # fmt: skip
    u.link(f"{p}tcp")
    u.joint(f"{p}tcp_joint", f"{p}hand", f"{p}tcp", xyz=(0, 0, TCP_IN_HAND))


def build() -> str:
    u = Urdf()
    u.link("world")
    u.link("stand", 40.0, geoms=[('<box size="0.30 0.90 0.80"/>', (0, 0, STAND_HEIGHT / 2), (0, 0, 0))])
    u.joint("stand_joint", "world", "stand")
    _arm(u, "left", ARM_Y)
    _arm(u, "right", -ARM_Y)
    return '<?xml version="1.0"?>\n<robot name="panda_dual">\n' + "\n".join(u.parts) + "\n</robot>\n"


if __name__ == "__main__":
    (HERE / "panda_dual.urdf").write_text(build())
    print(f"wrote {HERE / 'panda_dual.urdf'}")

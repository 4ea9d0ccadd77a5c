"""A small URDF writer shared by the robots' generators (robots/*/generate_urdf.py).

Numbers only: links with a point-mass-like inertia and primitive collision geometry,
joints with origin, axis and limits (given in degrees, written in radians).
"""

from __future__ import annotations

import math

import numpy as np

DEG = math.pi / 180.0


def fmt(v) -> str:
    return " ".join(f"{x:.12g}" if abs(x) > 1e-12 else "0" for x in v)


def rpy(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:
        return (math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0)
    return (math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0]))


class Urdf:
    def __init__(self) -> None:
        self.parts: list[str] = []

    def link(self, name: str, mass: float = 0.0, com=(0, 0, 0), geoms=()) -> None:
        out = [f'  <link name="{name}">']
        if mass > 0:
            i = max(mass * 0.002, 1e-4)  # [EST] inertia of a ~0.1 m body
            out += [
                "    <inertial>",
                f'      <origin xyz="{fmt(com)}"/>',
                f'      <mass value="{mass:.6g}"/>',
                f'      <inertia ixx="{i:.3g}" iyy="{i:.3g}" izz="{i:.3g}" ixy="0" ixz="0" iyz="0"/>',
                "    </inertial>",
            ]
        for g in geoms:
            out += [
                "    <collision>",
                f'      <origin xyz="{fmt(g[1])}" rpy="{fmt(g[2])}"/>',
                "      <geometry>",
                f"        {g[0]}",
                "      </geometry>",
                "    </collision>",
            ]
        out.append("  </link>")
        self.parts.append("\n".join(out))

    def joint(self, name, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None, limit=None, vel=0.0, kind="revolute", mimic=None) -> None:
        out = [
            f'  <joint name="{name}" type="{kind if axis is not None else "fixed"}">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            f'    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>',
        ]
        if axis is not None:
            out.append(f'    <axis xyz="{fmt(axis)}"/>')
            lo, hi = limit
            out.append(f'    <limit lower="{lo * DEG:.8f}" upper="{hi * DEG:.8f}" velocity="{vel:.6g}" effort="100"/>')
        if mimic:
            out.append(f'    <mimic joint="{mimic}" multiplier="1" offset="0"/>')
        out.append("  </joint>")
        self.parts.append("\n".join(out))

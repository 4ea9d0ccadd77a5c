"""World state: plain, serialisable data that crosses process boundaries.

A ``WorldState`` holds every joint value, every movable object's pose and which
object each hand holds (with the object's pose relative to the TCP). It is what the
two planning worlds are synchronised from (thesis 5.1.3) and what a report records.
JSON round-trips are lossless (floats are written with ``repr``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class Pose:
    """A rigid transform: position [m] and unit quaternion (x, y, z, w)."""

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    @staticmethod
    def from_xyz_yaw(x: float, y: float, z: float, yaw: float = 0.0) -> Pose:
        """Pose from a position [m] and a rotation about z [rad]."""
        return Pose((float(x), float(y), float(z)), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))

    @staticmethod
    def from_se3(M: pin.SE3) -> Pose:
        q = pin.Quaternion(M.rotation).coeffs()  # x, y, z, w
        if q[3] < 0:
            q = -q
        return Pose(tuple(float(v) for v in M.translation), tuple(float(v) for v in q))  # type: ignore[arg-type]

    def to_se3(self) -> pin.SE3:
        x, y, z, w = self.quaternion
        return pin.SE3(pin.Quaternion(w, x, y, z).normalized().matrix(), np.array(self.position))

    @staticmethod
    def stack(poses) -> tuple[np.ndarray, np.ndarray]:
        """The rotations (n, 3, 3) and positions (n, 3) of many poses at once: ``to_se3``'s
        matrices (the quaternions normalised) without a pinocchio object per pose."""
        q = np.array([p.quaternion for p in poses], float).reshape(-1, 4)
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        x, y, z, w = q.T
        R = np.empty((len(q), 3, 3))
        R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
        R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
        R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
        return R, np.array([p.position for p in poses], float).reshape(-1, 3)

    @property
    def yaw(self) -> float:
        """Rotation about z [rad] (meaningful for poses upright on a support)."""
        R = self.to_se3().rotation
        return math.atan2(R[1, 0], R[0, 0])

    def to_json(self) -> dict[str, list[float]]:
        return {"position": list(self.position), "quaternion": list(self.quaternion)}

    @staticmethod
    def from_json(d: dict[str, Any]) -> Pose:
        return Pose(tuple(d["position"]), tuple(d["quaternion"]))  # type: ignore[arg-type]


@dataclass(frozen=True)
class Attachment:
    """An object held by the hand of ``side``; ``tcp_T_object`` is its pose in the TCP frame."""

    object: str
    side: str
    tcp_T_object: Pose


@dataclass
class WorldState:
    """Joint values [rad], object poses (world frame) and attachments, keyed by name."""

    joints: dict[str, float]
    objects: dict[str, Pose] = field(default_factory=dict)
    attachments: dict[str, Attachment] = field(default_factory=dict)  # by side

    def copy(self) -> WorldState:
        """An independent copy. Poses and attachments are frozen (tuples of floats): the dicts are
        copied, their values shared -- the same as a deep copy, 40x faster (a hand-over's search
        copies a world per candidate: 1.4 s of the dual Panda's 4.5 s validation of one, deep)."""
        return WorldState(dict(self.joints), dict(self.objects), dict(self.attachments))

    def q(self, joint_names: tuple[str, ...]) -> np.ndarray:
        return np.array([self.joints[j] for j in joint_names])

    def with_q(self, joint_names: tuple[str, ...], q: np.ndarray) -> WorldState:
        out = self.copy()
        out.joints = {j: float(v) for j, v in zip(joint_names, q, strict=True)}
        return out

    def held_by(self, side: str) -> str | None:
        a = self.attachments.get(side)
        return a.object if a else None

    def holders_of(self, obj: str) -> tuple[str, ...]:
        """Every side holding ``obj``: two while a hand-over transfers it or both hands carry it."""
        return tuple(side for side, a in sorted(self.attachments.items()) if a.object == obj)

    def holder_of(self, obj: str) -> str | None:
        for side, a in self.attachments.items():
            if a.object == obj:
                return side
        return None

    def to_json(self) -> dict[str, Any]:
        return {
            "joints": dict(self.joints),
            "objects": {k: v.to_json() for k, v in self.objects.items()},
            "attachments": {s: {"object": a.object, "tcp_T_object": a.tcp_T_object.to_json()} for s, a in self.attachments.items()},
        }

    @staticmethod
    def from_json(d: dict[str, Any]) -> WorldState:
        return WorldState(
            joints={k: float(v) for k, v in d["joints"].items()},
            objects={k: Pose.from_json(v) for k, v in d["objects"].items()},
            attachments={s: Attachment(a["object"], s, Pose.from_json(a["tcp_T_object"])) for s, a in d["attachments"].items()},
        )

    def dumps(self) -> str:
        return json.dumps(self.to_json(), sort_keys=True)

    @staticmethod
    def loads(text: str) -> WorldState:
        return WorldState.from_json(json.loads(text))

"""Forward kinematics and Jacobians through pinocchio, on a ``RobotSpec``'s model."""

from __future__ import annotations

import threading

import numpy as np
import pinocchio as pin

from robots.errors import UnknownNameError
from robots.spec import RobotSpec

_SHARED = threading.local()


class Kinematics:
    """FK for one robot. Owns its own ``pin.Data``; not shared between threads."""

    @staticmethod
    def shared(spec: RobotSpec) -> Kinematics:
        """One instance per robot and thread, for users that finish with it within each call
        (every method here does): building one costs a ``pin.Data`` (~1-2 ms)."""
        cache = _SHARED.__dict__.setdefault("kin", {})
        kin = cache.get(id(spec))
        if kin is None or kin.spec is not spec:
            kin = cache[id(spec)] = Kinematics(spec)
        return kin

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.model = spec.model
        self.data = spec.model.createData()
        # joint_names order -> pinocchio q order (identical for serial revolute URDFs)
        self._to_pin = np.array([spec.model.idx_qs[spec.model.getJointId(j)] for j in spec.joint_names])

    def pin_q(self, q: np.ndarray) -> np.ndarray:
        out = np.empty(self.model.nq)
        out[self._to_pin] = q
        return out

    def frame_id(self, frame: str) -> int:
        fid = self.model.getFrameId(frame)
        if fid >= self.model.nframes:
            raise UnknownNameError("frame", frame, [f.name for f in self.model.frames])
        return fid

    def frame_pose(self, q: np.ndarray, frame: str) -> pin.SE3:
        """Pose of a frame in the world (robot base) frame."""
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, self.pin_q(q))
        return pin.updateFramePlacement(self.model, self.data, fid).copy()

    def tcp_pose(self, q: np.ndarray, side: str) -> pin.SE3:
        return self.frame_pose(q, self.spec.arm(side).tcp)

    def frame_jacobian(self, q: np.ndarray, frame: str, group: str) -> np.ndarray:
        """6 x n Jacobian of a frame (LOCAL_WORLD_ALIGNED) w.r.t. a group's joints."""
        fid = self.frame_id(frame)
        J = pin.computeFrameJacobian(self.model, self.data, self.pin_q(q), fid, pin.LOCAL_WORLD_ALIGNED)
        cols = self._to_pin[self.spec.indices(group)]
        return J[:, cols]


def pose_error(a: pin.SE3, b: pin.SE3) -> tuple[float, float]:
    """(position error [m], orientation error [rad]) between two poses."""
    return float(np.linalg.norm(a.translation - b.translation)), float(np.linalg.norm(pin.log3(a.rotation.T @ b.rotation)))

"""The replay's frames of a kinematic motion: what the viewer draws (executor/view), recorded
by the simulator when asked (``record``) -- a view of the motion, not one of its checks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from executor.world import World
from planners.trajectory import Trajectory
from robots.kinematics import Kinematics


def motion_frames(world: World, traj: Trajectory, idx: np.ndarray, t0: float) -> list[dict]:
    """20 frames per second of the motion (and its end): joints, every object's pose (held ones
    follow their hand) [x, y, z, qx, qy, qz, qw], what each hand holds."""
    kin = Kinematics(world.spec)
    qq = world.q.copy()
    step = max(1, round(0.05 / traj.dt))
    out = []
    for k in [*list(range(0, len(traj.times), step)), len(traj.times) - 1]:
        qq[idx] = traj.positions[k]
        objects = {n: [*p.position, *p.quaternion] for n, p in world.state.objects.items()}
        for side, att in world.state.attachments.items():
            T = kin.tcp_pose(qq, side) * att.tcp_T_object.to_se3()
            objects[att.object] = [*map(float, T.translation), *map(float, _quat(T.rotation))]
        out.append(
            {
                "t_s": round(t0 + float(traj.times[k]), 4),
                "q": [round(float(v), 6) for v in qq],
                "objects": {n: [round(float(v), 6) for v in pose] for n, pose in objects.items()},
                "held": sorted(a.object for a in world.state.attachments.values()),
                "held_by": {side: a.object for side, a in sorted(world.state.attachments.items())},
            }
        )
    return out


def _quat(R: np.ndarray):
    return pin.Quaternion(R).coeffs()

"""Kinematic simulator: executes timed trajectories on the master world, checking them.

Every motion is re-checked as a whole -- both arms, carried objects -- at the
planning resolution against the full robot and scene (with the execution padding,
see planners.motion), and against every joint, velocity, acceleration and jerk
limit. A motion that collides or breaks a limit stops at that moment; the world is
left as it was before the step (the caller works on a copy and commits on success).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from executor.world import World
from planners.motion import EXECUTION_PADDING_SHARE
from planners.smoothing import segment_states
from planners.trajectory import Trajectory
from planners.verify import limit_violations
from robots.collision import CollisionChecker
from robots.kinematics import Kinematics


@dataclass
class Execution:
    ok: bool
    duration_s: float
    collisions: list[dict] = field(default_factory=list)  # {"t_s", "a", "b"}
    problems: list[str] = field(default_factory=list)
    frames: list[dict] = field(default_factory=list)


def execute(
    world: World, traj: Trajectory, resolution_rad: float, allowed: tuple[tuple[str, str], ...] = (), record: bool = False, t0: float = 0.0
) -> Execution:
    """Run ``traj`` on ``world`` (modified only if the whole motion is clean)."""
    spec, scene = world.spec, world.scene
    idx = np.array([spec.joint_index(j) for j in traj.joint_names])
    out = Execution(True, traj.duration)
    if np.max(np.abs(world.q[idx] - traj.start)) > 1e-6:
        out.ok = False
        out.problems.append(
            f"trajectory starts {np.degrees(np.max(np.abs(world.q[idx] - traj.start))):.3f} deg away from the robot's configuration"
        )
        return out
    # velocity, acceleration and jerk from the positions alone, the robot at rest before and after
    problems = limit_violations(traj.times, traj.positions, traj.joint_names, spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx])
    q = world.q.copy()
    for k in range(len(traj.times)):
        q[idx] = traj.positions[k]
        bad = spec.limit_violations(q, tol=1e-9)
        if bad:
            problems.append(f"t = {traj.times[k]:.3f} s: " + "; ".join(bad))
            break
    if problems:
        out.ok, out.problems = False, problems
        return out
    checker = CollisionChecker(spec, scene, world.state, wall=False, allowed=allowed, padding=spec.padding_m * EXECUTION_PADDING_SHARE)
    q = world.q.copy()
    prev = traj.positions[0]
    for k in range(len(traj.times)):
        for s in segment_states(prev, traj.positions[k], resolution_rad) if k else [prev]:
            q[idx] = s
            if not checker.is_free(q):
                out.ok = False
                out.duration_s = float(traj.times[k])
                out.collisions = [{"t_s": round(float(traj.times[k]), 4), "a": c.a, "b": c.b} for c in checker.contacts(q)]
                return out
        prev = traj.positions[k]
    if record:
        kin = Kinematics(spec)
        qq = world.q.copy()
        step = max(1, round(0.05 / traj.dt))  # 20 frames per second is plenty for a viewer
        for k in [*list(range(0, len(traj.times), step)), len(traj.times) - 1]:
            qq[idx] = traj.positions[k]
            # every object's pose [x, y, z, qx, qy, qz, qw]: held ones follow their hand
            objects = {n: [*p.position, *p.quaternion] for n, p in world.state.objects.items()}
            for side, att in world.state.attachments.items():
                T = kin.tcp_pose(qq, side) * att.tcp_T_object.to_se3()
                objects[att.object] = [*map(float, T.translation), *map(float, _quat(T.rotation))]
            out.frames.append(
                {
                    "t_s": round(t0 + float(traj.times[k]), 4),
                    "q": [round(float(v), 6) for v in qq],
                    "objects": {n: [round(float(v), 6) for v in pose] for n, pose in objects.items()},
                    "held": sorted(a.object for a in world.state.attachments.values()),
                    "held_by": {side: a.object for side, a in sorted(world.state.attachments.items())},
                }
            )
    world.q[idx] = traj.end
    return out


def _quat(R: np.ndarray):
    import pinocchio as pin

    return pin.Quaternion(R).coeffs()

"""Kinematic simulator: executes timed trajectories on the master world, checking them.

Every motion is re-checked as a whole -- both arms, carried objects -- at the
planning resolution against the full robot and scene (with the execution padding,
see planners.motion), and against every joint, velocity, acceleration and jerk
limit; where both hands hold one object (a hand-over's transfer, a two-handed carry) the
hands must keep their relative pose within 1 mm and 0.5 deg at every sample. A motion that
collides or breaks a limit stops at that moment; the world is
left as it was before the step (the caller works on a copy and commits on success).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import pinocchio as pin

from executor.frames import motion_frames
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
    #: an object both hands hold: the largest difference between its pose as each hand holds
    #: it, over every sample [m, rad] (None: no such object)
    chain_error: tuple[float, float] | None = None
    #: a physics simulator's measurements (executor/physics.py); None: kinematic
    physics: dict | None = None


CHAIN_TOLERANCE = (0.001, math.radians(0.5))  # the hands' relative pose on a closed chain: 1 mm, 0.5 deg


def chain_errors(world: World, traj: Trajectory, kin: Kinematics) -> tuple[float, float, float] | None:
    """Largest (position [m], rotation [rad]) error of the closed chain over the samples and
    the time of the worst one, for an object both hands hold; None when no object is."""
    holders: dict[str, list] = {}
    for att in world.state.attachments.values():
        holders.setdefault(att.object, []).append(att)
    pairs = [h for h in holders.values() if len(h) == 2]
    if not pairs:
        return None
    spec = world.spec
    idx = np.array([spec.joint_index(j) for j in traj.joint_names])
    q = world.q.copy()
    worst = (0.0, 0.0, 0.0)
    for k in range(len(traj.times)):
        q[idx] = traj.positions[k]
        for a, b in pairs:
            A = kin.tcp_pose(q, a.side) * a.tcp_T_object.to_se3()
            B = kin.tcp_pose(q, b.side) * b.tcp_T_object.to_se3()
            e = (float(np.linalg.norm(A.translation - B.translation)), float(np.linalg.norm(pin.log3(A.rotation.T @ B.rotation))))
            if e[0] / CHAIN_TOLERANCE[0] + e[1] / CHAIN_TOLERANCE[1] > worst[0] / CHAIN_TOLERANCE[0] + worst[1] / CHAIN_TOLERANCE[1]:
                worst = (e[0], e[1], float(traj.times[k]))
    return worst


def execute(
    world: World, traj: Trajectory, resolution_rad: float, allowed: tuple[tuple[str, str], ...] = (), record: bool = False, t0: float = 0.0
) -> Execution:
    """Run ``traj`` on ``world`` (modified only if the whole motion is clean)."""
    spec = world.spec
    idx = np.array([spec.joint_index(j) for j in traj.joint_names])
    out = Execution(True, traj.duration)
    off = float(np.max(np.abs(world.q[idx] - traj.start)))
    if off > 1e-6:
        out.ok = False
        out.problems.append(f"trajectory starts {np.degrees(off):.3f} deg away from the robot's configuration")
        return out
    out.problems = _limit_problems(world, traj, idx, out)
    if out.problems:
        out.ok = False
        return out
    hit = _first_collision(world, traj, idx, resolution_rad, allowed)
    if hit is not None:
        out.ok, out.duration_s, out.collisions = False, hit[0], hit[1]
        return out
    if record:
        out.frames = motion_frames(world, traj, idx, t0)
    world.q[idx] = traj.end
    return out


def _limit_problems(world: World, traj: Trajectory, idx: np.ndarray, out: Execution) -> list[str]:
    """Velocity, acceleration and jerk from the positions alone (the robot at rest before and
    after), every joint limit at every sample, and the closed chain where both hands hold one
    object (its error is left in ``out.chain_error``)."""
    spec = world.spec
    problems = limit_violations(traj.times, traj.positions, traj.joint_names, spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx])
    q = world.q.copy()
    for k in range(len(traj.times)):
        q[idx] = traj.positions[k]
        bad = spec.limit_violations(q)
        if bad:
            problems.append(f"t = {traj.times[k]:.3f} s: " + "; ".join(bad))
            break
    chain = chain_errors(world, traj, Kinematics.shared(spec))
    if chain is not None:  # both hands hold one object: they must keep their relative pose
        out.chain_error = chain[:2]
        problems += [broken] if (broken := chain_broken(*chain)) else []
    return problems


def chain_broken(position_m: float, rotation_rad: float, t_s: float) -> str | None:
    """Why a closed chain with this largest error (at ``t_s``) breaks, beyond 1 mm or 0.5 deg; None: it holds."""
    if position_m <= CHAIN_TOLERANCE[0] and rotation_rad <= CHAIN_TOLERANCE[1]:
        return None
    return (
        f"t = {t_s:.3f} s: the closed chain breaks: the hands' relative pose is off by "
        f"{position_m * 1000:.2f} mm and {math.degrees(rotation_rad):.2f} deg (at most 1 mm and 0.5 deg)"
    )


def _first_collision(world: World, traj: Trajectory, idx: np.ndarray, resolution_rad: float, allowed) -> tuple[float, list[dict]] | None:
    """The time and contacts of the motion's first collision at the resolution, with the execution padding."""
    spec = world.spec
    checker = CollisionChecker(
        spec, world.scene, world.state, wall=False, allowed=allowed, padding=spec.padding_m * EXECUTION_PADDING_SHARE
    )
    q = world.q.copy()
    prev = traj.positions[0]
    for k in range(len(traj.times)):  # k = 0: the first sample (a zero-length segment); then each segment to the next
        for s in segment_states(prev, traj.positions[k], resolution_rad):
            q[idx] = s
            if not checker.is_free(q):
                t = float(traj.times[k])
                return t, [{"t_s": round(t, 4), "a": c.a, "b": c.b} for c in checker.contacts(q)]
        prev = traj.positions[k]
    return None


class Simulator(Protocol):
    """What the runner asks of a simulator: run a timed motion on a world (changed only where it
    ran clean), say what happened -- the kinematic one below, MuJoCo in executor/physics.py.
    ``start``: before the first step, the world as the simulator has it (it may change it:
    physics lets it settle). ``effect``: the world was changed by a grab, place, open or close
    (``before_q``: its joints before); the simulator's hands follow (None: nothing to do).
    ``finish``: the run's measurements at its end (None: none)."""

    def start(self, world: World) -> str | None: ...

    def execute(self, world: World, traj: Trajectory, allowed: tuple[tuple[str, str], ...], t0: float) -> Execution: ...

    def effect(self, world: World, before_q: np.ndarray, act, t0: float) -> Execution | None: ...

    def finish(self, world: World) -> dict | None: ...


class KinematicSimulator:
    """The runner's simulator (``executor.runner.Simulator``): executes a timed motion on a world,
    checks it as :func:`execute` does, and says what happened; the world changes only if the
    whole motion ran clean."""

    name = "kinematic"

    def __init__(self, resolution_rad: float, record: bool = False) -> None:
        self.resolution_rad, self.record = resolution_rad, record

    def execute(self, world: World, traj: Trajectory, allowed: tuple[tuple[str, str], ...], t0: float) -> Execution:
        return execute(world, traj, self.resolution_rad, allowed, self.record, t0)

    def start(self, world: World) -> str | None:
        return None

    def effect(self, world: World, before_q: np.ndarray, act, t0: float) -> Execution | None:
        return None  # the world's hands are the simulated ones

    def finish(self, world: World) -> dict | None:
        return None

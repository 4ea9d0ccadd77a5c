"""Time parameterisation with Ruckig (thesis 6.2): ``segments`` timing.

The default, ``continuous`` timing, blends the corners (planners/blend.py). Here every
straight segment of the geometric path is timed from rest to rest with *phase*
synchronisation: all joints start and stop together and the motion stays on
the segment that was collision-checked. Velocity, acceleration and jerk limits come
from the robot profile. The result is sampled at a fixed control period.
"""

from __future__ import annotations

import itertools

import numpy as np
import ruckig

from planners import verify
from planners.errors import PlannersError
from planners.trajectory import Trajectory

DEFAULT_DT = 0.01  # control period [s]: 100 Hz


def time_parameterize(
    path: np.ndarray,
    joint_names: tuple[str, ...],
    max_velocity: np.ndarray,
    max_acceleration: np.ndarray,
    max_jerk: np.ndarray,
    dt: float = DEFAULT_DT,
) -> Trajectory:
    """Time a piecewise-linear joint path (k x n) [rad] into a sampled trajectory."""
    path = np.asarray(path, float)
    n = path.shape[1]
    if len(path) == 1:
        return Trajectory.hold(joint_names, path[0], dt)
    otg = ruckig.Ruckig(n)
    segments = []
    for a, b in itertools.pairwise(path):
        if np.max(np.abs(b - a)) < 1e-12:
            continue
        inp = ruckig.InputParameter(n)
        inp.current_position, inp.target_position = a.tolist(), b.tolist()
        inp.current_velocity = inp.current_acceleration = [0.0] * n
        inp.target_velocity = inp.target_acceleration = [0.0] * n
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(max_velocity), list(max_acceleration), list(max_jerk)
        inp.synchronization = ruckig.Synchronization.Phase
        traj = ruckig.Trajectory(n)
        result = otg.calculate(inp, traj)
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            raise PlannersError(f"Ruckig could not time a segment: {result}")
        segments.append(traj)
    if not segments:
        return Trajectory.hold(joint_names, path[0], dt)
    return Trajectory.from_pieces(segments, joint_names, path[-1], dt)  # Ruckig ends within ~1e-15; pinned to the path


def rest_to_rest_s(distance: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """The slowest joint's time-optimal rest-to-rest time for these distances (trapezoid or triangle)."""
    d = np.abs(distance)
    tri = d < v * v / a
    t = np.where(tri, 2.0 * np.sqrt(d / a), d / v + v / a)
    return float(np.max(t)) if len(t) else 0.0


def limit_violations(traj: Trajectory, max_velocity, max_acceleration, max_jerk) -> list[str]:
    """Every velocity / acceleration / jerk limit the sampled trajectory breaks, derived from its
    positions (planners.verify), and whether it ends at rest."""
    out = verify.limit_violations(traj.times, traj.positions, traj.joint_names, max_velocity, max_acceleration, max_jerk)
    if len(traj.times) >= 2 and np.any(
        np.abs(traj.positions[-1] - traj.positions[-2]) / (traj.times[-1] - traj.times[-2]) > max_acceleration * traj.dt * (1 + 1e-6) + 1e-9
    ):
        out.append("does not end at rest")
    return out

"""Checks of a sampled trajectory that trust nothing but its positions and times.

Velocity, acceleration and jerk are derived from the positions by divided differences
at the control period: the k-th divided difference of a trajectory equals a weighted
average of its k-th derivative (Peano kernel of a B-spline, non-negative), so whatever
limit the true motion keeps, its differences keep too; a trajectory whose velocity
fields lie (zeroed, stale) is judged by where it actually goes (issue 10.20).
Used by the planner before it returns a trajectory and by the simulator before it runs one.
"""

from __future__ import annotations

import numpy as np

#: relative slack: samples are exact to ~1e-12 rad, but two arms merged onto one time
#: grid interpolate the shorter arm's last partial period linearly
REL_TOL = {"velocity": 1e-6, "acceleration": 1e-3, "jerk": 1e-3}


def derivatives(times: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Velocity, acceleration and jerk estimates (N-1, N-2, N-3 rows) from positions alone."""
    t = np.asarray(times, float)
    p = np.asarray(positions, float)
    if len(t) < 2:
        z = np.zeros((0, p.shape[1] if p.ndim == 2 else 0))
        return z, z, z
    v = np.diff(p, axis=0) / np.diff(t)[:, None]  # 1st divided difference = v(xi)
    a = np.diff(v, axis=0) / ((t[2:] - t[:-2]) / 2.0)[:, None]  # 2 * 2nd divided difference
    j = np.diff(a, axis=0) / ((t[3:] - t[:-3]) / 3.0)[:, None]  # 6 * 3rd divided difference
    return v, a, j


def at_rest_around(times: np.ndarray, positions: np.ndarray, n: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """The motion with the robot standing still ``n`` control periods before and after it.

    A motion starts from and ends in a standing robot: a jump in velocity at either end is
    an acceleration (and a jerk) like any other.
    """
    t = np.asarray(times, float)
    p = np.asarray(positions, float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.01
    before = t[0] - dt * np.arange(n, 0, -1)
    after = t[-1] + dt * np.arange(1, n + 1)
    return np.concatenate([before, t, after]), np.vstack([np.repeat(p[:1], n, 0), p, np.repeat(p[-1:], n, 0)])


def limit_violations(times, positions, joint_names, max_velocity, max_acceleration, max_jerk, *, from_rest: bool = True) -> list[str]:
    """Every joint whose derived velocity, acceleration or jerk exceeds its limit, with where.

    ``from_rest``: the robot stands still before and after the motion (see at_rest_around).
    """
    t = np.asarray(times, float)
    out: list[str] = []
    if len(t) >= 2 and np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        return [f"times do not increase at sample {k + 1} (t = {t[k + 1]:.4f} s)"]
    if not np.all(np.isfinite(positions)):
        return ["positions are not finite (NaN or infinity)"]
    if from_rest and len(t):
        t, positions = at_rest_around(t, positions)
    for kind, values, limit, unit in zip(
        ("velocity", "acceleration", "jerk"),
        derivatives(t, positions),
        (max_velocity, max_acceleration, max_jerk),
        ("rad/s", "rad/s^2", "rad/s^3"),
        strict=True,
    ):
        if len(values) == 0:
            continue
        peak = np.max(np.abs(values), axis=0)
        lim = np.asarray(limit, float)
        for jnt in np.flatnonzero(peak > lim * (1 + REL_TOL[kind]) + 1e-9):
            k = int(np.argmax(np.abs(values[:, jnt])))
            out.append(f"{joint_names[jnt]}: {kind} {peak[jnt]:.4f} > {lim[jnt]:.4f} {unit} near t = {t[k]:.3f} s")
    return out

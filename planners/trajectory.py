"""Timed joint trajectories, sampled at a fixed control period."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def sample_times(duration: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, ... and the exact end ``duration`` (the last step may be shorter)."""
    times = np.arange(int(np.floor(duration / dt + 1e-9)) + 1) * dt
    return np.append(times, duration) if duration - times[-1] > 1e-9 else times


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Positions [rad], velocities [rad/s] and accelerations [rad/s^2] at ``times`` [s].

    Samples are ``dt`` apart except the last, which is the exact end of the motion.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray  # (N,)
    positions: np.ndarray  # (N, n)
    velocities: np.ndarray  # (N, n)
    accelerations: np.ndarray  # (N, n)
    dt: float

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0

    @property
    def start(self) -> np.ndarray:
        return self.positions[0]

    @property
    def end(self) -> np.ndarray:
        return self.positions[-1]

    def at(self, t: float) -> np.ndarray:
        """Joint positions at time t [s] (held at the ends; linear between samples)."""
        if t <= 0 or len(self.times) == 1:
            return self.positions[0].copy()
        if t >= self.duration:
            return self.positions[-1].copy()
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        t0, t1 = self.times[k], self.times[k + 1]
        a = (t - t0) / (t1 - t0)
        return (1 - a) * self.positions[k] + a * self.positions[k + 1]

    @staticmethod
    def from_pieces(pieces, joint_names: tuple[str, ...], end: np.ndarray, dt: float) -> Trajectory:
        """Pieces one after the other (each with ``duration`` and ``at_time(t) -> (p, v, a)``,
        as Ruckig's trajectories have), sampled every ``dt``; exactly at ``end`` and at rest last."""
        pieces = [p for p in pieces if p.duration > 0]
        starts = np.concatenate([[0.0], np.cumsum([p.duration for p in pieces])])
        times = sample_times(float(starts[-1]), dt)
        n = len(end)
        P, V, A = np.empty((len(times), n)), np.empty((len(times), n)), np.empty((len(times), n))
        if not pieces:
            P[:], V[:], A[:] = end, 0.0, 0.0
        # each sample to the piece it falls in (the earlier one at a boundary); a piece with
        # ``sample(ts)`` is sampled at all its times at once
        which = np.clip(np.searchsorted(starts[1:-1], times, side="left"), 0, max(len(pieces) - 1, 0))
        for k, piece in enumerate(pieces):
            rows = np.flatnonzero(which == k)
            if not len(rows):
                continue
            local = np.minimum(times[rows] - starts[k], piece.duration)
            if hasattr(piece, "sample"):
                P[rows], V[rows], A[rows] = piece.sample(local)
            elif hasattr(piece, "profiles"):  # a Ruckig trajectory
                P[rows], V[rows], A[rows] = np.moveaxis(ruckig_samples(piece, local), 1, 0)
            else:
                for i, t in zip(rows, local, strict=True):
                    P[i], V[i], A[i] = piece.at_time(float(t))
        P[-1], V[-1], A[-1] = end, 0.0, 0.0  # exactly at the path's end, at rest
        return Trajectory(tuple(joint_names), times, P, V, A, dt)

    @staticmethod
    def hold(joint_names: tuple[str, ...], q: np.ndarray, dt: float) -> Trajectory:
        """A motionless trajectory at q."""
        z = np.zeros((1, len(q)))
        return Trajectory(tuple(joint_names), np.zeros(1), np.asarray(q, float)[None, :], z, z.copy(), dt)

    def merge(self, other: Trajectory) -> Trajectory:
        """Both trajectories side by side (e.g. two 7-DOF arms into one 14-DOF motion).

        The shorter one holds its end position until the longer one finishes.
        """
        if set(self.joint_names) & set(other.joint_names):
            raise ValueError("merge needs disjoint joint sets")
        dt = min(self.dt, other.dt)
        times = sample_times(max(self.duration, other.duration), dt)
        return Trajectory(
            self.joint_names + other.joint_names,
            times,
            np.hstack([self._resample(times, self.positions), other._resample(times, other.positions)]),
            np.hstack([self._resample(times, self.velocities, hold_zero=True), other._resample(times, other.velocities, hold_zero=True)]),
            np.hstack(
                [self._resample(times, self.accelerations, hold_zero=True), other._resample(times, other.accelerations, hold_zero=True)]
            ),
            dt,
        )

    def then(self, other: Trajectory) -> Trajectory:
        """This trajectory followed by ``other`` (same joints)."""
        if self.joint_names != other.joint_names:
            raise ValueError("then needs the same joints")
        shift = self.duration
        return Trajectory(
            self.joint_names,
            np.concatenate([self.times, other.times[1:] + shift]),
            np.vstack([self.positions, other.positions[1:]]),
            np.vstack([self.velocities, other.velocities[1:]]),
            np.vstack([self.accelerations, other.accelerations[1:]]),
            self.dt,
        )

    def _resample(self, times: np.ndarray, values: np.ndarray, hold_zero: bool = False) -> np.ndarray:
        out = np.empty((len(times), values.shape[1]))
        for j in range(values.shape[1]):
            out[:, j] = np.interp(times, self.times, values[:, j])
        if hold_zero:
            out[times > self.duration] = 0.0
        return out

    def to_json(self) -> dict[str, Any]:
        return {
            "joint_names": list(self.joint_names),
            "dt": self.dt,
            "times": self.times.tolist(),
            "positions": self.positions.tolist(),
        }


def ruckig_samples(traj, ts: np.ndarray) -> np.ndarray:
    """(position, velocity, acceleration) x degree of freedom of a Ruckig trajectory (one
    section) at every time of ``ts``: (len(ts), 3, dofs), as ``Trajectory.at_time`` computes
    them -- each degree's phase by the upper bound of its cumulative phase times, its state
    integrated from the phase's start in Ruckig's Horner form, on at the final state past the
    end -- without a Python call per time. A profile that starts with a brake or acceleration
    pre-phase (not modelled here) is sampled by ``at_time``."""
    ts = np.asarray(ts, float)
    profiles = traj.profiles[0]
    out = np.empty((len(ts), 3, len(profiles)))
    if any(pr.brake.duration > 0 or pr.accel.duration > 0 for pr in profiles) or len(traj.profiles) > 1:
        for i, t in enumerate(ts):
            out[i] = np.array(traj.at_time(float(t))).reshape(3, len(profiles))
        return out
    for d, pr in enumerate(profiles):
        t_sum = np.cumsum(pr.t)
        k = np.where(ts >= traj.duration, 7, np.minimum(np.searchsorted(t_sum, ts, side="right"), 7))  # Ruckig: t >= duration is past the end
        inside = k < 7
        t0 = np.where(k > 0, t_sum[np.maximum(k - 1, 0)], 0.0)
        jerk = np.where(inside, np.asarray(pr.j)[np.minimum(k, 6)], 0.0)
        p0, v0, a0 = np.asarray(pr.p)[k], np.asarray(pr.v)[k], np.asarray(pr.a)[k]
        t = ts - t0
        out[:, 0, d] = p0 + t * (v0 + t * (a0 / 2 + t * jerk / 6))
        out[:, 1, d] = v0 + t * (a0 + t * jerk / 2)
        out[:, 2, d] = a0 + t * jerk
    return out

"""Timed joint trajectories, sampled at a fixed control period."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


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
        T = max(self.duration, other.duration)
        n = int(np.floor(T / dt + 1e-9))
        times = np.arange(n + 1) * dt
        if T - times[-1] > 1e-9:
            times = np.append(times, T)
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

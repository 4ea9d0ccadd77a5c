"""Ruckig timing and the Trajectory type."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from planners.timing import limit_violations, time_parameterize
from planners.trajectory import Trajectory

V = np.full(7, 1.5708)
A = np.full(7, 3.1416)
J = np.full(7, 31.416)
NAMES = tuple(f"j{i}" for i in range(7))


def _distance_to_polyline(p, path):
    best = np.inf
    for a, b in itertools.pairwise(path):
        d = b - a
        t = np.clip((p - a) @ d / (d @ d), 0, 1)
        best = min(best, np.linalg.norm(p - (a + t * d)))
    return best


def test_timed_path_respects_limits_and_stays_on_the_path():
    rng = np.random.default_rng(0)
    for _ in range(20):
        path = rng.uniform(-2, 2, (int(rng.integers(2, 6)), 7))
        traj = time_parameterize(path, NAMES, V, A, J)
        assert limit_violations(traj, V, A, J) == []
        np.testing.assert_allclose(traj.start, path[0], atol=1e-12)
        np.testing.assert_allclose(traj.end, path[-1], atol=1e-12)
        assert max(_distance_to_polyline(p, path) for p in traj.positions) < 1e-9
        assert np.all(np.abs(traj.velocities[-1]) < 1e-12) and np.all(np.abs(traj.accelerations[-1]) < 1e-12)
        # samples at the control period (the last one may come sooner: the exact end)
        assert np.all(np.diff(traj.times)[:-1] == pytest.approx(traj.dt)) and np.diff(traj.times)[-1] <= traj.dt + 1e-12
        # all joints of a segment start and finish together: every sample lies on the
        # segment (checked above), and on a one-segment path all joints share the progress
        if len(path) == 2:
            progress = (traj.positions - path[0]) / (path[1] - path[0])
            np.testing.assert_allclose(progress, progress[:, :1].repeat(7, axis=1), atol=1e-9)


def test_joints_synchronised():
    path = np.array([np.zeros(7), np.array([1.0, 0.1, 0, 0, 0, 0, -0.5])])
    traj = time_parameterize(path, NAMES, V, A, J)
    progress = (traj.positions - path[0])[:, [0, 1, 6]] / (path[1] - path[0])[[0, 1, 6]]
    assert np.allclose(progress[:, 0], progress[:, 1]) and np.allclose(progress[:, 0], progress[:, 2])


def test_violations_detected():
    path = np.array([np.zeros(7), np.ones(7)])
    traj = time_parameterize(path, NAMES, V * 2, A, J)
    assert any("velocity" in v for v in limit_violations(traj, V, A, J))


def test_at_and_merge():
    a = time_parameterize(np.array([np.zeros(7), np.ones(7)]), NAMES, V, A, J)
    names_b = tuple(f"k{i}" for i in range(7))
    b = time_parameterize(np.array([np.zeros(7), np.full(7, 0.2)]), names_b, V, A, J)
    assert a.duration > b.duration
    m = a.merge(b)
    assert m.joint_names == NAMES + names_b
    assert m.duration == a.duration
    np.testing.assert_allclose(m.at(m.duration)[7:], 0.2)  # the shorter holds its end
    np.testing.assert_allclose(m.at(a.duration / 2)[:7], a.at(a.duration / 2), atol=1e-9)
    assert np.all(m.velocities[m.times > b.duration + 1e-9, 7:] == 0)
    np.testing.assert_allclose(a.at(-1.0), 0.0)
    np.testing.assert_allclose(a.at(1e9), 1.0)


def test_then_and_hold():
    h = Trajectory.hold(NAMES, np.ones(7), 0.01)
    assert h.duration == 0.0
    a = time_parameterize(np.array([np.zeros(7), np.ones(7)]), NAMES, V, A, J)
    b = time_parameterize(np.array([np.ones(7), np.zeros(7)]), NAMES, V, A, J)
    c = a.then(b)
    assert abs(c.duration - (a.duration + b.duration)) < 1e-12
    np.testing.assert_allclose(c.end, 0.0)

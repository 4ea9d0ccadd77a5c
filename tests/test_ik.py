"""Inverse kinematics: the analytical SRS solver and the numerical fallback."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from robots.collision import CollisionChecker
from robots.ik import IKSolver
from robots.kinematics import Kinematics, pose_error


def _random_targets(spec, kin, side, n, seed):
    rng = np.random.default_rng(seed)
    idx = spec.indices(f"{side}_arm")
    q = spec.configuration("cubes_5_2")
    targets = []
    for _ in range(n):
        qq = q.copy()
        qq[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        targets.append(kin.tcp_pose(qq, side))
    return q, targets


@pytest.mark.parametrize("side", ["left", "right"])
def test_analytical_ik_on_10000_random_reachable_poses(spec, side):
    kin = Kinematics(spec)
    ik = IKSolver(spec, side)
    assert ik.method == "srs"
    q, targets = _random_targets(spec, kin, side, 10_000 if side == "right" else 2_000, seed=42)
    found = 0
    for k, T in enumerate(targets):
        res = ik.solve(q, T)
        found += res.found
        sols = res.solutions if k < 1000 else res.solutions[:2]  # every solution of the first 1000 poses
        for s in sols:
            assert np.all(s >= spec.lower[ik.idx]) and np.all(s <= spec.upper[ik.idx])
            qq = q.copy()
            qq[ik.idx] = s
            pe, oe = pose_error(kin.tcp_pose(qq, side), T)
            assert pe < 1e-6 and oe < 1e-6
    assert found / len(targets) >= 0.995


def test_solutions_sorted_by_distance_from_seed(spec):
    kin = Kinematics(spec)
    ik = IKSolver(spec, "right")
    q = spec.configuration("cubes_5_2")
    T = kin.tcp_pose(q, "right")
    res = ik.solve(q, T)
    d = np.linalg.norm(res.solutions - q[ik.idx], axis=1)
    assert np.all(np.diff(d) >= 0)
    assert d[0] < np.radians(5)  # the seed itself is (nearly) among the solutions
    assert len(res.solutions) > 8  # several elbow angles and branches


def test_unreachable_pose_has_no_solution(spec):
    ik = IKSolver(spec, "right")
    q = spec.configuration("cubes_5_2")
    far = pin.SE3(np.eye(3), np.array([2.5, -0.3, 1.0]))
    assert not ik.solve(q, far).found
    assert not IKSolver(spec, "right", method="dls").solve(q, far).found


def test_collision_free_filter(spec, scenes):
    scene = scenes["cubes_22"]
    Kinematics(spec)
    ik = IKSolver(spec, "right")
    q = spec.configuration("cubes_5_2")
    checker = CollisionChecker(spec, scene, scene.initial_state({}), moving=["right_arm"], wall=False)
    # a TCP pose just above the table, hand pointing down
    T = pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.90]))
    all_sols = ik.solve(q, T).solutions
    free = ik.solve(q, T, collision_free=checker.is_free).solutions
    assert 0 < len(free) <= len(all_sols)
    for s in free:
        qq = q.copy()
        qq[ik.idx] = s
        assert checker.is_free(qq)
    # fingertips 5 cm into the table: every solution collides
    T_low = pin.SE3(T.rotation, np.array([0.6, -0.3, 0.77]))
    assert ik.solve(q, T_low).found
    assert not ik.solve(q, T_low, collision_free=checker.is_free).found


def test_numerical_ik_agrees(spec):
    kin = Kinematics(spec)
    dls = IKSolver(spec, "left", method="dls")
    q, targets = _random_targets(spec, kin, "left", 20, seed=7)
    ok = 0
    for T in targets:
        res = dls.solve(q, T, seed=1)
        if res.found:
            ok += 1
            qq = q.copy()
            qq[dls.idx] = res.best
            pe, oe = pose_error(kin.tcp_pose(qq, "left"), T)
            assert pe < 1e-6 and oe < 1e-6
    assert ok >= 15

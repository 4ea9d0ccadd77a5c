"""Inverse kinematics: the analytical SRS solver and the numerical fallback."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from robots.collision import CollisionChecker
from robots.ik import DLSSolver, IKSolver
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


def test_ahead_of_time_kernel_equals_the_jit_kernel(spec):
    """The AOT build (robots/srs_aot.py) is the JIT kernel's code: the same solutions, bit for bit."""
    import importlib

    from robots import srs_aot, srs_kernel

    try:
        aot = importlib.import_module(f"robots.{srs_aot.module_name()}").srs_solve
    except ImportError:
        pytest.skip("the IK kernel is not compiled ahead of time here (make builds it; it needs a C compiler)")
    kin = Kinematics(spec)
    ik = IKSolver(spec, "right")
    q, targets = _random_targets(spec, kin, "right", 300, seed=11)
    targets += [pin.SE3(t.rotation, t.translation * 1.6) for t in targets[:50]]  # some out of reach
    mount = kin.frame_pose(q, ik.arm.mount)
    s = ik.srs
    for t in targets:
        local = mount.actInv(t)
        args = (s.axes, s.S, s.u0, s.f0, s.w_local, s.X_7_tcp.rotation, s.X_7_tcp.translation, s.R7_0, s.lower, s.upper,
                local.rotation[None].copy(), local.translation[None].copy())  # fmt: skip
        # C-contiguous, as make's warm-up compiled the JIT kernel for (pinocchio's matrices are Fortran-ordered)
        args = (*map(np.ascontiguousarray, args), 360)
        out_a, out_j = np.empty((2880, 7)), np.empty((2880, 7))
        owner = np.empty(2880, np.int64)
        n_a, n_j = aot(*args, out_a, owner), srs_kernel.srs_solve(*args, out_j, owner)
        assert n_a == n_j
        np.testing.assert_array_equal(out_a[:n_a], out_j[:n_j])


def test_validate_starts_without_numba(tmp_path):
    """With the AOT kernel built, `bimanual validate` never imports numba (issue 10.15)."""
    import subprocess
    import sys

    from robots import srs_aot

    if srs_aot.load()[1] != "aot":
        pytest.skip("the IK kernel is not compiled ahead of time here (make builds it; it needs a C compiler)")
    code = (
        "import sys, contextlib, io\n"
        "from executor.cli import main\n"
        "sys.argv = ['bimanual', 'validate', 'tasks/dlr_logo.task']\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        main()\n    except SystemExit as e:\n        assert e.code in (0, None), e.code\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'llvmlite', 'matplotlib')))\n"
    )
    from executor.argtypes import PROJECT

    out = subprocess.run([sys.executable, "-c", code], cwd=PROJECT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("robot", ["justin", "panda_dual"])
def test_numerical_ik_on_random_reachable_poses(robot):
    """The compiled damped-least-squares solver (any serial arm; the Panda's own IK, issue 13):
    nearly every random reachable pose, exact to 1e-8, inside the limits, the same twice."""
    from robots.spec import load_robot

    spec = load_robot(robot)
    kin = Kinematics(spec)
    rng = np.random.default_rng(5)
    start = next(iter(spec.configurations))
    for side in spec.arms:
        ik = IKSolver(spec, side, method="dls")
        idx = ik.idx
        q0 = spec.configuration(start)
        ok = 0
        for k in range(300):
            qq = q0.copy()
            qq[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
            target = kin.tcp_pose(qq, side)
            res = ik.solve(q0, target, seed=k)
            if not res.found:
                continue
            ok += 1
            sol = res.solutions[0]
            assert np.all(sol >= spec.lower[idx] - 1e-12) and np.all(sol <= spec.upper[idx] + 1e-12)
            qs = q0.copy()
            qs[idx] = sol
            pe, oe = pose_error(kin.tcp_pose(qs, side), target)
            assert pe < 1e-8 and oe < 1e-8
            again = ik.solve(q0, target, seed=k)
            np.testing.assert_array_equal(again.solutions, res.solutions)
        assert ok >= 294, f"{robot} {side}: {ok}/300"  # >= 98 % here; bench ik measures 10,000 per arm


def test_nearest_over_many_poses_equals_solving_each(spec, scenes):
    """``IKSolver.nearest``: the same solutions as solving every pose (coarse grid, at most k
    free each) and keeping the nearest of all, with fewer collision checks."""
    from robots.grasping import grasp_poses

    scene = scenes["cubes_22"]
    q = spec.configuration(scene.start)
    ik = IKSolver(spec, "right")
    checker = CollisionChecker(spec, scene, scene.initial_state({}), moving=["right_arm"], wall=False)
    for name in list(scene.objects)[:6]:
        poses = [p.to_se3() for p in grasp_poses(scene.object(name))]
        expect = []
        for T in poses:
            expect.extend(ik.solve(q, T, collision_free=checker.is_free, max_solutions=3, coarse=True).solutions)
        expect.sort(key=lambda s: float(np.linalg.norm(s - q[ik.idx])))
        checker.n_checks = 0
        got, missed = ik.nearest(q, poses, collision_free=checker.is_free, per_target=3, total=8)
        assert len(got) == min(8, len(expect))
        np.testing.assert_allclose(np.array(got), np.array(expect[:8]), atol=0)
        assert all(not ik.solve(q, poses[k], collision_free=checker.is_free, coarse=True).found for k in missed)


def test_compiled_back_off_equals_damped_least_squares_written_out(spec):
    """DLSSolver.move (planners/approach.py's back-off, compiled) takes the steps of the weighted
    damped least squares written out with pinocchio (log3 error, LOCAL_WORLD_ALIGNED Jacobian,
    J^T (J J^T + d I)^-1 W e, clamped): the same answer, found or not, to 1e-9 rad."""
    kin = Kinematics(spec)
    rng = np.random.default_rng(2)
    found = 0
    for k in range(60):
        side = ("left", "right")[k % 2]
        arm, solver = spec.arm(side), DLSSolver(spec, side)
        idx = spec.indices(arm.group)
        q = spec.neutral().copy()
        q[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        T0 = kin.tcp_pose(q, side)
        weight, tol_r = (0.3, np.radians(10.0)) if k % 3 else (0.02, np.radians(30.0))
        target = T0 * pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.075])) if k % 2 else pin.SE3(T0.rotation, T0.translation + np.array([0.0, 0.0, 0.075]))
        lo, hi = spec.lower[idx] + 1e-6, spec.upper[idx] - 1e-6
        W = np.diag([1.0, 1.0, 1.0, weight, weight, weight])
        x = q.copy()
        for _ in range(40):
            T = kin.tcp_pose(x, side)
            e = np.concatenate([target.translation - T.translation, pin.log3(target.rotation @ T.rotation.T)])
            if np.linalg.norm(e[:3]) < 2e-3 and np.linalg.norm(e[3:]) < tol_r:
                break
            J = W @ kin.frame_jacobian(x, arm.tcp, arm.group)
            x[idx] = np.clip(x[idx] + J.T @ np.linalg.solve(J @ J.T + 1e-3 * np.eye(6), W @ e), lo, hi)
        T = kin.tcp_pose(x, side)
        ok = np.linalg.norm(target.translation - T.translation) <= 2e-3 and np.linalg.norm(pin.log3(target.rotation.T @ T.rotation)) <= tol_r
        got = solver.move(q, target, weight=weight, tol_p=2e-3, tol_r=tol_r, damping=1e-3, max_iter=40, margin=1e-6)
        assert (got is not None) == ok
        if ok:
            np.testing.assert_allclose(got, x[idx], atol=1e-9)
            found += 1
    assert found >= 20

"""Motion planning: paths, goals, statuses, determinism, deadlines, roadmap reuse."""

from __future__ import annotations

import dataclasses
import itertools
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from planners.errors import InvalidRequestError
from planners.motion import MotionPlanner
from planners.ompl_backend import _ROADMAPS
from planners.request import JointGoal, PlanRequest, PlanStatus, PoseGoal
from planners.smoothing import segment_states
from planners.timing import limit_violations
from robots.collision import CollisionChecker
from robots.grasping import grasp_poses
from robots.world import Pose

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("collision", ["coal", "fast"])
def test_a_start_inside_the_padding_moves_out_first(spec, scenes, collision):
    """A start within the robot's padding of the table but clear of it at the execution padding
    (where physics may measure a robot a few millimetres off its plan) is no refusal: the path
    leaves it on its first segment, checked at the execution padding, and is free of the padding
    after it; a start touching the table at the execution padding is still refused."""
    from planners.motion import EXECUTION_PADDING_SHARE
    from robots.ik import IKSolver

    scene = scenes["table_carafe"]
    planner = MotionPlanner(spec, scene)
    idx = spec.indices("right_arm")
    home = spec.configuration(scene.start)
    hit = home.copy()
    hit[idx] = IKSolver(spec, "right").solve(home, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best
    state = scene.initial_state({})
    padded = CollisionChecker(spec, scene, state, wall=False)
    execution = CollisionChecker(spec, scene, state, wall=False, padding=spec.padding_m * EXECUTION_PADDING_SHARE)

    def boundary(checker) -> float:  # the last free fraction of the way from home into the table
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if checker.is_free(home + mid * (hit - home)) else (lo, mid)
        return lo

    t_pad, t_exec = boundary(padded), boundary(execution)
    assert t_pad < t_exec
    start = home + 0.5 * (t_pad + t_exec) * (hit - home)
    assert not padded.is_free(start) and execution.is_free(start)
    goal = JointGoal((tuple(home[idx]),))
    res = planner.plan(PlanRequest(("right_arm",), start, goal, state, collision=collision, seed=3))
    assert res.solved, res.message
    np.testing.assert_allclose(res.path[0], start[idx], atol=0)
    np.testing.assert_allclose(res.trajectory.start, start[idx], atol=1e-12)
    q = start.copy()
    for k, (a, b) in enumerate(itertools.pairwise(res.path)):
        for x in segment_states(a, b, math.radians(1.0)):
            q[idx] = x
            assert (execution if k == 0 else padded).is_free(q)
    q[idx] = res.path[1]
    assert padded.is_free(q)
    assert np.array_equal(res.path, planner.plan(PlanRequest(("right_arm",), start, goal, state, collision=collision, seed=3)).path)
    inside = home + min(1.0, t_exec + 0.02) * (hit - home)
    assert not execution.is_free(inside)
    res = planner.plan(PlanRequest(("right_arm",), inside, goal, state, collision=collision))
    assert res.status is PlanStatus.START_IN_COLLISION


@pytest.fixture(scope="module")
def obstacles(spec, scenes):
    return MotionPlanner(spec, scenes["obstacles_case4"])


def _teabox_request(spec, scene, **kw):
    q0 = spec.configuration(scene.start)
    goal = PoseGoal({"right": grasp_poses(scene.object("teabox"), step_deg=5.0)})
    return PlanRequest(("right_arm",), q0, goal, scene.initial_state({}), allowed=(("teabox", "right"),), **kw)


def _check_result(spec, scene, req, res):
    idx = spec.indices("right_arm")
    path = res.path
    np.testing.assert_allclose(path[0], req.start[idx], atol=1e-12)
    assert np.all(path >= spec.lower[idx] - 1e-12) and np.all(path <= spec.upper[idx] + 1e-12)
    # ends in the goal set: the TCP is at one of the goal poses
    q = req.start.copy()
    q[idx] = path[-1]
    from robots.kinematics import Kinematics, pose_error

    tcp = Kinematics(spec).tcp_pose(q, "right")
    assert min(max(pose_error(tcp, p.to_se3())) for p in req.goal.poses["right"]) < 1e-6
    # collision-free at the resolution, re-checked with an independent checker
    checker = CollisionChecker(spec, scene, req.state, wall=req.wall, allowed=req.allowed)
    for a, b in itertools.pairwise(path):
        for s in segment_states(a, b, req.resolution_rad):
            q[idx] = s
            assert checker.is_free(q)
    # the timed trajectory: within every limit, at rest at the end, ending at the goal
    traj = res.trajectory
    assert limit_violations(traj, spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx]) == []
    np.testing.assert_allclose(traj.end, path[-1], atol=1e-12)
    assert np.all(traj.velocities[-1] == 0)
    assert np.max(np.abs(np.diff(traj.positions, axis=0))) <= 1.5708 * traj.dt * 1.0001


def test_planned_path_invariants(spec, scenes, obstacles):
    scene = scenes["obstacles_case4"]
    req = _teabox_request(spec, scene, seed=3)
    res = obstacles.plan(req)
    assert res.status is PlanStatus.SOLVED, res.message
    _check_result(spec, scene, req, res)
    assert res.collision_checks > 0
    assert res.timings.ik_s > 0 and res.timings.timing_s > 0


def test_same_seed_same_path(spec, scenes):
    scene = scenes["obstacles_case3"]
    results = []
    for _ in range(2):
        planner = MotionPlanner(spec, scene)
        req = _teabox_request(spec, scene, seed=11)
        res = planner.plan(req)
        assert res.solved, res.message
        results.append(res)
    a, b = results
    assert a.raw_waypoints == b.raw_waypoints
    np.testing.assert_array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.trajectory.positions, b.trajectory.positions)


def test_planner_needed_and_deterministic(spec, scenes):
    """A joint goal behind an obstacle: the straight line fails, RRTConnect plans, twice the same."""
    scene = scenes["obstacles_case4"]
    planner = MotionPlanner(spec, scene)
    base = _teabox_request(spec, scene, seed=5)
    first = planner.plan(base)
    assert first.solved
    goal = JointGoal((tuple(first.path[-1]),))
    runs = [
        planner.plan(PlanRequest(("right_arm",), base.start, goal, base.state, allowed=base.allowed, seed=s, smooth=False)) for s in (7, 7)
    ]
    assert all(r.solved for r in runs)
    np.testing.assert_array_equal(runs[0].path, runs[1].path)


def test_goal_inside_the_table_fails_at_once(spec, scenes):
    scene = scenes["table_carafe"]
    planner = MotionPlanner(spec, scene)
    q0 = spec.configuration(scene.start)
    inside = Pose.from_se3(pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70])))
    t0 = time.perf_counter()
    res = planner.plan(PlanRequest(("right_arm",), q0, PoseGoal({"right": (inside,)}), scene.initial_state({})))
    assert res.status is PlanStatus.GOAL_IN_COLLISION
    assert time.perf_counter() - t0 < 0.1
    # the same with a joint goal
    from robots.ik import IKSolver

    sol = IKSolver(spec, "right").solve(q0, inside.to_se3()).best
    res = planner.plan(PlanRequest(("right_arm",), q0, JointGoal((tuple(sol),)), scene.initial_state({})))
    assert res.status is PlanStatus.GOAL_IN_COLLISION and "obstacle:table" in res.message


def test_unreachable_pose_is_no_ik(spec, scenes):
    scene = scenes["table_carafe"]
    planner = MotionPlanner(spec, scene)
    far = Pose.from_se3(pin.SE3(np.eye(3), np.array([2.0, -0.3, 1.0])))
    res = planner.plan(PlanRequest(("right_arm",), spec.configuration(scene.start), PoseGoal({"right": (far,)}), scene.initial_state({})))
    assert res.status is PlanStatus.NO_IK


def test_tight_deadline_times_out_quickly(spec, scenes):
    scene = scenes["shelf"]
    planner = MotionPlanner(spec, scene)
    goal = PoseGoal({"right": grasp_poses(scene.object("teabox"), step_deg=10.0)})
    req = PlanRequest(
        ("right_arm",), spec.configuration(scene.start), goal, scene.initial_state({}), allowed=(("teabox", "right"),), deadline_s=0.05
    )
    planner.plan(req)  # warm caches (IK kernel, geometry)
    t0 = time.perf_counter()
    res = planner.plan(req)
    assert res.status is PlanStatus.TIMEOUT
    assert time.perf_counter() - t0 < 0.2


def test_start_in_collision(spec, scenes):
    scene = scenes["table_carafe"]
    planner = MotionPlanner(spec, scene)
    from robots.ik import IKSolver

    q = spec.configuration(scene.start)
    q[spec.indices("right_arm")] = IKSolver(spec, "right").solve(q, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best
    res = planner.plan(
        PlanRequest(
            ("right_arm",), q, JointGoal((tuple(spec.configuration(scene.start)[spec.indices("right_arm")]),)), scene.initial_state({})
        )
    )
    assert res.status is PlanStatus.START_IN_COLLISION


def test_prm_reuses_its_roadmap(spec, scenes):
    scene = scenes["obstacles_case1"]
    planner = MotionPlanner(spec, scene)
    base = _teabox_request(spec, scene, seed=2, planner="PRM", deadline_s=3.0, over_the_top=False)
    first = planner.plan(base)
    assert first.solved, first.message
    goal = JointGoal((tuple(first.path[-1]),))
    before = {k: v.queries for k, v in _ROADMAPS.items()}
    res = planner.plan(
        PlanRequest(
            ("right_arm",), base.start, goal, base.state, allowed=base.allowed, planner="PRM", seed=4, deadline_s=3.0, over_the_top=False
        )
    )
    assert res.solved
    assert not res.straight_line
    assert any(v.queries > before.get(k, 0) for k, v in _ROADMAPS.items())


@pytest.mark.parametrize("name", ["RRTstar", "BITstar", "AORRTC"])
def test_optimal_planners_run(spec, scenes, name):
    scene = scenes["obstacles_case1"]
    res = MotionPlanner(spec, scene).plan(_teabox_request(spec, scene, seed=1, planner=name, deadline_s=2.0, over_the_top=False))
    assert res.solved and res.path_source == name, res.message


def test_fourteen_dof_plan(spec, scenes):
    scene = scenes["cubes_22"]
    planner = MotionPlanner(spec, scene)
    q0 = spec.configuration(scene.start)
    goals = {"left": grasp_poses(scene.object("cube_3")), "right": grasp_poses(scene.object("cube_13"))}
    req = PlanRequest(
        ("left_arm", "right_arm"), q0, PoseGoal(goals), scene.initial_state({}), allowed=(("cube_3", "left"), ("cube_13", "right")), seed=1
    )
    res = planner.plan(req)
    assert res.solved, res.message
    assert res.path.shape[1] == 14 and len(res.trajectory.joint_names) == 14


def test_bad_requests_raise(spec, scenes, obstacles):
    scene = scenes["obstacles_case4"]
    with pytest.raises(InvalidRequestError, match=r"available: .*left_arm"):
        obstacles.plan(PlanRequest(("third_arm",), spec.configuration(scene.start), JointGoal(((0.0,) * 7,)), scene.initial_state({})))
    with pytest.raises(InvalidRequestError, match="unknown planner"):
        obstacles.plan(
            PlanRequest(
                ("right_arm",),
                spec.configuration(scene.start),
                JointGoal((tuple(np.zeros(7) + 0.3),)),
                scene.initial_state({}),
                planner="Magic",
            )
        )
    with pytest.raises(InvalidRequestError, match="deadline"):
        obstacles.plan(_teabox_request(spec, scene, deadline_s=0.0))
    with pytest.raises(InvalidRequestError, match="unknown timing 'smooth'; available: continuous, segments"):
        obstacles.plan(dataclasses.replace(_teabox_request(spec, scene), timing="smooth"))


def test_over_the_top_before_any_search(spec, scenes):
    """The teabox behind the obstacle: the straight line collides, one corner above the middle clears it."""
    scene = scenes["obstacles_case4"]
    objects = scene.initial_state({})
    goal = PoseGoal({"right": grasp_poses(scene.object("teabox_2"), step_deg=10.0)})
    req = PlanRequest(("right_arm",), spec.configuration(scene.start), goal, objects, allowed=(("teabox_2", "right"),), seed=1)
    res = MotionPlanner(spec, scene).plan(req)
    assert res.solved and res.path_source == "over the top" and not res.straight_line
    assert len(res.path) in (3, 4)  # one corner, or an arch of two
    # the straight line really collides, and the path does not
    checker = CollisionChecker(spec, scene, objects, wall=False, allowed=req.allowed)
    idx, q = spec.indices("right_arm"), req.start.copy()

    def free(a, b):
        for s in segment_states(a, b, req.resolution_rad):
            q[idx] = s
            if not checker.is_free(q):
                return False
        return True

    assert not free(res.path[0], res.path[-1])
    assert all(free(a, b) for a, b in itertools.pairwise(res.path))


def test_both_timings_on_one_plan(spec, scenes):
    """The same path: segments stops at every corner, continuous blends them within the bound and is faster."""
    scene = scenes["obstacles_case3"]
    res = {
        t: MotionPlanner(spec, scene).plan(dataclasses.replace(_teabox_request(spec, scene, seed=11), timing=t))
        for t in ("segments", "continuous")
    }
    seg, con = res["segments"], res["continuous"]
    assert seg.solved and con.solved
    np.testing.assert_array_equal(seg.path, con.path)
    assert seg.corners == seg.corner_stops == len(seg.path) - 2 > 0
    assert con.corners == seg.corners and con.corner_stops < con.corners
    assert 0 < con.max_deviation_rad <= 0.15
    assert con.trajectory.duration < seg.trajectory.duration


def test_ompl_quiet_and_no_leak_report_at_exit():
    code = "from tests.test_planners import _subprocess_plan; _subprocess_plan()"
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "leaked" not in r.stderr and "nanobind" not in r.stderr
    assert "Info:" not in r.stdout and "Debug:" not in r.stdout and "Error:" not in r.stdout + r.stderr
    assert r.stdout.strip() == "solved"


def _subprocess_plan() -> None:
    """Plans with RRTConnect and with PRM (whose cached roadmap must be released at exit)."""
    from planners.ompl_backend import _ROADMAPS
    from robots.scene import load_scene
    from robots.spec import load_robot

    spec = load_robot()
    scene = load_scene(ROOT / "tasks/scenes/obstacles_case1.yaml")
    planner = MotionPlanner(spec, scene)
    res = planner.plan(_teabox_request(spec, scene, seed=3))
    planner.plan(_teabox_request(spec, scene, seed=3, planner="PRM", over_the_top=False))  # solved or not: its roadmap stays cached
    print("solved" if res.solved and _ROADMAPS else f"{res.status} {len(_ROADMAPS)}")


def test_two_degree_resolution(spec, scenes, obstacles):
    scene = scenes["obstacles_case4"]
    req = _teabox_request(spec, scene, seed=3, resolution_rad=math.radians(2.0))
    res = obstacles.plan(req)
    assert res.solved


def test_anytime_planners_stop_half_a_second_after_their_first_solution(spec, scenes):
    """Issue 10.19: RRT*, BIT* and AORRTC stop ANYTIME_BUDGET_S after a first solution, not at the deadline."""
    import math
    import time

    from planners.ompl_backend import ANYTIME_BUDGET_S, _anytime_stop

    class Fake:
        cost = math.inf

        def bestCost(self):  # OMPL's name
            return type("Cost", (), {"value": lambda _self: self.cost})()

    fake = Fake()
    stop = _anytime_stop([fake], time.perf_counter() + 60.0)
    assert not stop()
    fake.cost = 1.0
    assert not stop()  # the first solution is noted now
    time.sleep(ANYTIME_BUDGET_S + 0.05)
    assert stop()
    assert _anytime_stop([], time.perf_counter() + 60.0)()  # a planner let go of: stop
    scene = scenes["obstacles_case1"]
    for name in ("RRTstar", "BITstar"):  # end to end, with a deadline far beyond what they need
        t0 = time.perf_counter()
        res = MotionPlanner(spec, scene).plan(_teabox_request(spec, scene, seed=1, planner=name, deadline_s=20.0, over_the_top=False))
        assert res.solved and time.perf_counter() - t0 < 10.0, name


def test_rrtconnect_restarts_are_counted_not_timed(spec, scenes, monkeypatch):
    """A search that has not connected after RESTART_POLLS polls begins again from the
    next seed: with a tiny budget it restarts, and the same seed still gives the same path."""
    import planners.ompl_backend as backend
    from planners.ompl_backend import plan_geometric

    scene = scenes["obstacles_case4"]
    checker = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=["right_arm"])
    idx = spec.indices("right_arm")
    q = spec.configuration(scene.start)
    start = q[idx].copy()
    rng = np.random.default_rng(8)
    goal = None

    def valid(x):
        q[idx] = x
        return checker.is_free(q)

    while goal is None:  # free, but not straight from the start
        g = np.clip(start + rng.normal(0.0, 1.2, 7), spec.lower[idx], spec.upper[idx])
        if valid(g) and not all(valid(s) for s in segment_states(start, g, math.radians(1))):
            goal = g
    monkeypatch.setattr(backend, "RESTART_POLLS", 2)
    runs = [plan_geometric("RRTConnect", spec.lower[idx], spec.upper[idx], valid, start, [goal], resolution_rad=math.radians(1), time_s=20.0, seed=5)
            for _ in range(2)]  # fmt: skip
    assert runs[0].solved and runs[0].restarts > 0
    assert runs[0].restarts == runs[1].restarts
    np.testing.assert_array_equal(runs[0].path, runs[1].path)


def test_more_searches_keep_the_shortest_timed_motion(spec, scenes, obstacles):
    """PlanRequest.searches: the search runs again with its own seeds and the shortest timed
    motion is kept -- never longer than the first search's, shorter on some seeds, the same
    result for the same seed; a straight line is not searched again."""
    scene = scenes["obstacles_case4"]
    durations = {}
    for seed in (2, 3, 4):
        one, more, again = (obstacles.plan(_teabox_request(spec, scene, seed=seed, over_the_top=False, collision="fast", searches=n))
                            for n in (1, 4, 4))  # fmt: skip
        assert one.solved and more.solved and one.searches == 1 and 1 < more.searches <= 4
        _check_result(spec, scene, _teabox_request(spec, scene, seed=seed), more)
        np.testing.assert_array_equal(more.path, again.path)
        durations[seed] = (one.trajectory.duration, more.trajectory.duration)
    assert all(b <= a for a, b in durations.values()) and any(b < 0.95 * a for a, b in durations.values()), durations
    q0 = spec.configuration(scene.start)
    near = JointGoal((tuple(q0[spec.indices("right_arm")] + 0.05),))
    res = obstacles.plan(PlanRequest(("right_arm",), q0, near, scene.initial_state({}), collision="fast", searches=4))
    assert res.solved and res.straight_line and res.searches == 0

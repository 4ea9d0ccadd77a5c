"""The fast collision core against coal, the reference (issue 14).

On 100,000 random configurations per scene -- in random worlds: objects moved, held by a
hand or by both, allowed contacts, the wall on or off, the whole robot or one arm moving --
the fast core never says free where coal says collision at the same padding. The other way
(fast says collision, coal free) is allowed by the stated tolerance: a cylinder is tested as
two square prisms (up to 8 % of its radius beyond it at the rim) and boxes with a negative
margin are shrunk by |margin| / (2 sqrt 3); it stays rare (asserted). Whole edges agree with
coal checking their states one by one, and planning with the fast core gives the same path
for the same seed and a motion coal finds free.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from pathlib import Path

import numpy as np
import pytest

from planners.errors import InvalidRequestError
from planners.motion import MotionPlanner
from planners.request import JointGoal, PlanRequest
from planners.smoothing import segment_states
from robots.collision import CollisionChecker
from robots.fastcollide import FastChecker
from robots.world import Attachment, Pose

ROOT = Path(__file__).resolve().parent.parent

CONFIGS_PER_SCENE = 100_000
SCENES = ["cubes_22", "table_carafe", "shelf", "obstacles_case3", "crossing", "tray"]


def _random_world(scene, rng):
    state = scene.initial_state({})
    names = list(scene.objects)
    for side in ("left", "right"):
        if names and rng.random() < 0.5:
            state.attachments[side] = Attachment(
                str(rng.choice(names)), side, Pose.from_xyz_yaw(0.0, 0.0, float(rng.uniform(0.02, 0.10)), float(rng.uniform(-3, 3)))
            )
    if names and rng.random() < 0.15:  # both hands on one object
        name = str(rng.choice(names))
        state.attachments["left"] = Attachment(name, "left", Pose.from_xyz_yaw(0.0, -0.05, 0.05, -1.0))
        state.attachments["right"] = Attachment(name, "right", Pose.from_xyz_yaw(0.0, 0.05, 0.05, 1.0))
    for name in names:
        if rng.random() < 0.3:
            x, y, z = rng.uniform(0.3, 0.9), rng.uniform(-0.6, 0.6), rng.uniform(0.70, 1.1)
            state.objects[name] = Pose.from_xyz_yaw(x, y, z, rng.uniform(-3, 3))
    allowed = [
        (str(n), str(rng.choice(["left", "right"])))
        for n in rng.choice(names, size=min(len(names), int(rng.integers(0, 3))), replace=False)
    ]
    return state, allowed


@pytest.mark.parametrize("scene_name", SCENES)
def test_the_fast_core_never_misses_a_collision(spec, scenes, scene_name):
    scene = scenes[scene_name]
    rng = np.random.default_rng(11)
    q0 = spec.configuration(scene.start)
    settings = [dict(wall=False, moving=None), dict(wall=True, moving=list(spec.arm_groups)), dict(wall=False, moving=["right_arm"])]
    compared = colliding = extra = 0
    worlds = 40
    for w in range(worlds):
        setting = settings[w % len(settings)]
        state, allowed = _random_world(scene, rng)
        coal = CollisionChecker(spec, scene, state, allowed=allowed, **setting)
        fast = FastChecker(coal)
        spread = 0.3 + 0.6 * rng.random()  # near the start (mostly free) to far from it (mostly colliding)
        for _ in range(CONFIGS_PER_SCENE // worlds):
            q = np.clip(q0 + rng.normal(0.0, spread, q0.shape), spec.lower, spec.upper)
            c, f = coal.is_free(q), fast.is_free(q)
            if f and not c:
                pytest.fail(f"{scene_name}: fast says free where coal finds {', '.join(map(str, coal.contacts(q)[:4]))}")
            extra += c and not f
            compared += 1
            colliding += not c
    assert compared >= CONFIGS_PER_SCENE
    assert 0.05 * compared < colliding < 0.95 * compared  # both answers were compared
    assert extra <= 0.01 * compared, f"the fast core adds {extra} collisions of {compared} (the stated tolerance allows a few)"


def _random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])  # fmt: skip


def test_the_primitive_tests_agree_with_coal():
    """Pairs of random capsules, spheres and boxes, placed so that about half touch: the
    kernel's verdict is coal's, except for box pairs within the stated shrink (margin < 0)."""
    import coal as hpp

    from robots import fast_kernel as K

    rng = np.random.default_rng(3)
    kinds = [K.SPHERE, K.CAPSULE, K.BOX]
    checked = differ = 0
    for _ in range(20_000):
        rows, shapes = np.zeros((2, K.GEOM_COLS)), []
        for r in range(2):
            k = int(rng.choice(kinds))
            size = rng.uniform(0.01, 0.2, 3)
            if k == K.SPHERE:
                shape, size[1:] = hpp.Sphere(size[0]), 0.0
            elif k == K.CAPSULE:
                shape, size[2] = hpp.Capsule(size[0], 2 * size[1]), 0.0
            else:
                shape = hpp.Box(*(2 * size))
            R, p = _random_rotation(rng), rng.uniform(-0.25, 0.25, 3)
            rows[r, :9], rows[r, K.G_P : K.G_P + 3], rows[r, K.G_SIZE : K.G_SIZE + 3] = R.ravel(), p, size
            rows[r, K.G_RADIUS] = size[0] + size[1] if k == K.CAPSULE else np.linalg.norm(size)  # bounding sphere
            rows[r, K.G_KIND] = k
            shapes.append((shape, hpp.Transform3s(R, p)))
        margin = float(rng.choice([0.0, -0.005]))
        rows[:, K.G_MARGIN] = margin
        req = hpp.CollisionRequest()
        req.security_margin = margin
        res = hpp.CollisionResult()
        coal_hit = hpp.collide(shapes[0][0], shapes[0][1], shapes[1][0], shapes[1][1], req, res) > 0
        fast_hit = bool(K._exact(rows, 0, 1))
        assert fast_hit or not coal_hit, f"coal finds a collision the kernel misses: {rows}"
        both_boxes = rows[0, K.G_KIND] == rows[1, K.G_KIND] == K.BOX
        if fast_hit != coal_hit:
            assert both_boxes and margin < 0, f"the verdicts differ outside the stated tolerance: {rows}"
            differ += 1
        checked += coal_hit
    assert 0.3 * 20_000 < checked < 0.7 * 20_000
    assert differ <= 0.01 * 20_000


@pytest.mark.parametrize("scene_name", ["cubes_22", "shelf"])
def test_whole_edges_agree_with_coal_state_by_state(spec, scenes, scene_name):
    scene = scenes[scene_name]
    rng = np.random.default_rng(5)
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    fast = FastChecker(coal)
    q0 = spec.configuration(scene.start)
    idx = np.concatenate([spec.indices(g) for g in spec.arm_groups])
    res = math.radians(1.0)
    same = 0
    for _ in range(300):
        a = q0.copy()
        a[idx] = np.clip(q0[idx] + rng.normal(0.0, 0.5, len(idx)), spec.lower[idx], spec.upper[idx])
        b = np.clip(a[idx] + rng.normal(0.0, 0.4, len(idx)), spec.lower[idx], spec.upper[idx])
        q = a.copy()
        coal_free = True
        for st in segment_states(a[idx], b, res):
            q[idx] = st
            if not coal.is_free(q):
                coal_free = False
                break
        fast_free = fast.edge_free(a, idx, a[idx], b, res)
        assert not (fast_free and not coal_free)
        same += fast_free == coal_free
    assert same >= 0.97 * 300


def test_one_twin_follows_its_checker_through_many_worlds(spec, scenes):
    """A FastChecker refreshed after each retarget (objects moved, taken, given back; other
    allowed contacts only) answers as a fresh one built for that world, and never says free
    where coal finds a collision."""
    scene = scenes["cubes_22"]
    rng = np.random.default_rng(21)
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=True, moving=list(spec.arm_groups))
    fast = FastChecker(coal)
    q0 = spec.configuration(scene.start)
    idx = np.concatenate([spec.indices(g) for g in spec.arm_groups])
    worlds = []
    for w in range(24):
        state, allowed = _random_world(scene, rng)
        if w % 3 == 2:  # the same world, other allowed contacts: only the pairs change
            state = worlds[-1]
        worlds.append(state)
        coal.retarget(state, allowed)
        fast.refresh()
        fresh = FastChecker(coal)
        for _ in range(300):
            q = q0.copy()
            q[idx] = np.clip(q0[idx] + rng.normal(0.0, 0.6, len(idx)), spec.lower[idx], spec.upper[idx])
            f = fast.is_free(q)
            assert f == fresh.is_free(q)
            assert not (f and not coal.is_free(q))


def test_a_sampled_trajectory_checked_in_one_call(spec, scenes):
    """``polyline_free``: the first edge that collides, as checking each edge gives."""
    scene = scenes["cubes_22"]
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    fast = FastChecker(coal)
    rng = np.random.default_rng(9)
    q0 = spec.configuration(scene.start)
    idx = np.concatenate([spec.indices(g) for g in spec.arm_groups])
    res = math.radians(1.0)
    hits = 0
    for _ in range(60):
        P = q0[idx] + np.cumsum(rng.normal(0.0, 0.06, (30, len(idx))), axis=0)
        P = np.clip(P, spec.lower[idx], spec.upper[idx])
        k = fast.polyline_free(q0, idx, P, res)
        expect = (
            0
            if not fast.edge_free(q0, idx, P[0], P[0], 0.0)
            else next((j for j in range(1, len(P)) if not fast.edge_free(q0, idx, P[j - 1], P[j], res)), -1)
        )
        assert k == expect
        hits += k >= 0
    assert 0 < hits < 60


@pytest.mark.parametrize(("scene_name", "groups"), [("obstacles_case4", ("right_arm",)), ("cubes_22", ("left_arm", "right_arm"))])
def test_compiled_over_the_top_search_equals_the_python_loop(spec, scenes, scene_name, groups):
    """planners/lift_kernel.py: the same candidate paths, in the same order, as the loop
    ``_lifted_path`` runs state by state for the coal back-end, on the same world."""
    from planners.motion import _fast
    from planners.request import PoseGoal
    from robots.grasping import grasp_poses

    scene = scenes[scene_name]
    planner = MotionPlanner(spec, scene)
    near = {side: [n for n, o in scene.objects.items() if (o.pose.position[1] > 0) == (side == "left")] for side in ("left", "right")}
    rng = np.random.default_rng(17)
    compared = found = 0
    for _ in range(6):  # each hand to an object on its side
        picks = {
            side: scene.object(str(rng.choice(near[side] or list(scene.objects)))) for side in ("left", "right") if f"{side}_arm" in groups
        }
        req = PlanRequest(groups, spec.configuration(scene.start), PoseGoal({s: grasp_poses(o) for s, o in picks.items()}),
                          scene.initial_state({}), allowed=tuple((o.name, s) for s, o in picks.items()), collision="fast")  # fmt: skip
        idx = planner._indices(groups)
        start = np.asarray(req.start, float)
        fast = _fast(planner.checker(req))
        goals, status, _ = planner._goal_set(req, idx, start, fast)
        if status is not None:
            continue

        def seg(a, b, fast=fast, start=start, idx=idx, res=req.resolution_rad):
            return fast.edge_free(start, idx, a, b, res)

        python = planner._lifted_path(req, idx, start[idx], goals, seg, math.inf)
        compiled = planner._lifted_path(req, idx, start[idx], goals, seg, math.inf, fast)
        assert python[1] == compiled[1]
        assert (python[0] is None) == (compiled[0] is None)
        if python[0] is not None:
            np.testing.assert_array_equal(python[0], compiled[0])
            found += 1
        compared += 1
    assert compared >= 4 and found >= 1


def test_planning_with_the_fast_core(spec, scenes):
    """Same seed, same path; the motion found is free for coal at the planning padding."""
    scene = scenes["obstacles_case3"]
    planner = MotionPlanner(spec, scene)
    start = spec.configuration(scene.start)
    idx = spec.indices("right_arm")
    rng = np.random.default_rng(2)
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=["right_arm"])
    goal = None
    while goal is None:  # a free goal away from the start
        q = start.copy()
        q[idx] = np.clip(start[idx] + rng.normal(0.0, 0.8, len(idx)), spec.lower[idx], spec.upper[idx])
        if coal.is_free(q):
            goal = q[idx]
    req = PlanRequest(("right_arm",), start, JointGoal((tuple(goal),)), scene.initial_state({}), deadline_s=5.0, seed=3, collision="fast")
    a, b = planner.plan(req), planner.plan(req)
    assert a.solved and b.solved, (a.status, a.message)
    assert np.array_equal(a.path, b.path)
    q = start.copy()
    for p0, p1 in zip(a.path[:-1], a.path[1:], strict=True):
        for st in segment_states(p0, p1, req.resolution_rad):
            q[idx] = st
            assert coal.is_free(q)
    bad = PlanRequest(("right_arm",), start, JointGoal((tuple(goal),)), scene.initial_state({}), collision="gpu")
    with pytest.raises(Exception, match="unknown collision back-end 'gpu'"):
        planner.plan(bad)


def test_a_task_runs_with_the_fast_core(tmp_path):
    """`run --collision fast`: planned with the fast core, executed and re-checked with coal; the same seed gives the same run."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    motions = []
    for k in range(2):
        report = tmp_path / f"r{k}.json"
        r = subprocess.run([sys.executable, "-m", "executor.cli", "run", "tasks/crossing.task", "--seed", "1", "--collision", "fast",
                            "--report", str(report)], cwd=root, capture_output=True, text=True, timeout=600)  # fmt: skip
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        rep = json.loads(report.read_text())
        assert rep["success"] and all(not s["collisions"] for s in rep["steps"])
        motions.append([round(s["execution_s"], 9) for s in rep["steps"]])
    assert motions[0] == motions[1]


def test_every_grasp_goal_coal_accepts_the_fast_core_accepts(spec):
    """Issue 20.17: the same contact tolerance as coal -- a padded finger that reaches a little
    into the object it is about to grasp is free for both (over the grasp sets of every scene);
    and the other way, with the hand in each of its named shapes, never free where coal finds a
    contact (the Panda's closed fingers in a cube square to its faces once were)."""
    from executor.world import World
    from robots.grasping import grasp_poses
    from robots.ik import IKSolver
    from robots.scene import load_scene
    from robots.spec import load_robot

    checked = reverse = 0
    for path in sorted((ROOT / "tasks" / "scenes").rglob("*.yaml")):
        scene = load_scene(path)
        robot = load_robot(scene.robot)
        world = World(robot, scene, robot.configuration(scene.start))
        ik = {s: IKSolver(robot, s) for s in robot.arms}
        for name, obj in scene.objects.items():
            poses = grasp_poses(obj, world.state.objects[name], height=robot.grasp_heights.get(obj.type.name))
            for side in robot.arms:
                coal = CollisionChecker(robot, scene, world.state, wall=False, moving=[robot.arm(side).group], allowed=((name, side),))
                fast = FastChecker(coal)
                idx = robot.indices(robot.arm(side).group)
                hand = robot.indices(robot.arm(side).hand)
                shapes = [robot.hand_configuration(robot.arm(side).hand, s) for s in robot.hand_configurations.get(robot.arm(side).hand, {})]
                for pose in poses[::2]:
                    for sol in ik[side].solve(world.q, pose.to_se3(), max_solutions=2).solutions:
                        q = world.q.copy()
                        q[idx] = sol
                        if coal.is_free(q):
                            checked += 1
                            assert fast.is_free(q), f"{path.name}: {side} grasp of {name}: coal free, fast core collides"
                        for shape in shapes:
                            q[hand] = shape
                            assert coal.is_free(q) or not fast.is_free(q), f"{path.name}: {side} grasp of {name}: fast free, coal collides"
                            reverse += 1
    assert checked > 1000 and reverse > 3000


def test_aligned_boxes_deep_inside_each_other_collide_within_a_touch_tolerance():
    """Two boxes with parallel edges (a gripper's finger square to a cube's face): the
    edge-edge axes are degenerate; with a touch tolerance they once came out apart at 2 cm
    deep (the depth term outweighed the degenerate axis' ~1e-12 overlap)."""
    from robots import fast_kernel as K

    yaw = math.radians(10.0)
    c, s = math.cos(yaw), math.sin(yaw)
    cube = (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)  # turned 10 deg about z
    finger = (c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0)  # the same axes, two of them reversed (a half turn about x)
    centre = (0.45, 0.45, 0.78)
    for depth_m, expect in ((0.02, True), (0.004, True), (0.001, False)):
        # the finger's centre 0.05 - depth_m off the cube's along the cube's y axis: they overlap by depth_m
        off = 0.05 - depth_m
        at = (centre[0] - s * off, centre[1] + c * off, 0.805)
        assert K._box_box(finger, at, (0.02, 0.02, 0.035), cube, centre, (0.03, 0.03, 0.03), 0.002) is expect, depth_m
        assert K._box_box(finger, at, (0.02, 0.02, 0.035), cube, centre, (0.03, 0.03, 0.03), 0.0)  # touching counts without a tolerance


def test_the_compiled_search_and_smoother(spec, scenes):
    """RRT-Connect and the smoother in one compiled call each (issue 24.3): the straight line
    collides, the search finds a path anyway; the same seed gives the same path, every edge of
    it (and of its smoothed form) is free for coal at the planning resolution, the smoother keeps
    the ends and never makes the path's time cost worse; a request that cannot use it is refused."""
    from planners import rrt_kernel, smoothing
    from planners.smoothing import time_cost

    scene = scenes["obstacles_case4"]
    planner = MotionPlanner(spec, scene)
    start = spec.configuration(scene.start)
    idx = spec.indices("right_arm")
    coal = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=["right_arm"])
    fast = FastChecker(coal)
    rng = np.random.default_rng(5)
    res = math.radians(1.0)

    def free(path) -> bool:
        q = start.copy()
        for p0, p1 in itertools.pairwise(path):
            for st in segment_states(p0, p1, res):
                q[idx] = st
                if not coal.is_free(q):
                    return False
        return True

    searched = 0
    for _ in range(40):
        q = start.copy()
        q[idx] = np.clip(start[idx] + rng.normal(0.0, 1.0, len(idx)), spec.lower[idx], spec.upper[idx])
        if not coal.is_free(q) or fast.edge_free(start, idx, start[idx], q[idx], res):
            continue  # a free goal the straight line cannot reach
        args = (fast, idx, start, start[idx], [q[idx]], spec.lower[idx], spec.upper[idx], 0.5, res, 7)
        a, _ = rrt_kernel.search(*args, time.perf_counter() + 5.0)
        b, _ = rrt_kernel.search(*args, time.perf_counter() + 5.0)
        assert a is not None and np.array_equal(a, b)
        assert np.array_equal(a[0], start[idx]) and np.array_equal(a[-1], q[idx]) and free(a)
        s = rrt_kernel.smoothed(fast, idx, start, a, spec.velocity[idx], res, 7)
        assert np.array_equal(s, rrt_kernel.smoothed(fast, idx, start, a, spec.velocity[idx], res, 7))
        assert np.array_equal(s[0], a[0]) and np.array_equal(s[-1], a[-1]) and free(s)
        assert time_cost(s, spec.velocity[idx]) <= time_cost(a, spec.velocity[idx]) + 1e-9
        searched += 1
        if searched == 4:
            break
    assert searched == 4
    assert rrt_kernel.CORNER_COST_S == smoothing.CORNER_COST_S

    req = PlanRequest(("right_arm",), start, JointGoal((tuple(q[idx]),)), scene.initial_state({}), seed=3, collision="fast",
                      search="compiled", over_the_top=False)  # fmt: skip
    got = planner.plan(req)
    assert got.solved and got.path_source == "RRTConnect (compiled)" and np.array_equal(got.path, planner.plan(req).path)
    for bad, match in ((dataclasses.replace(req, collision="coal"), "the compiled search is RRT-Connect on the fast collision core"),
                       (dataclasses.replace(req, search="gpu"), "unknown search 'gpu'")):  # fmt: skip
        with pytest.raises(InvalidRequestError, match=match):
            planner.plan(bad)


def test_a_task_runs_with_the_compiled_search(tmp_path):
    """`run --search compiled`: the same seed gives the same run, every motion re-checked with coal; a
    combination it cannot serve is one message."""
    import json
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    motions = []
    for k in range(2):
        report = tmp_path / f"r{k}.json"
        r = subprocess.run([sys.executable, "-m", "executor.cli", "run", "tasks/crossing.task", "--search", "compiled", "--report", str(report)],
                           cwd=root, capture_output=True, text=True, timeout=600)  # fmt: skip
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
        rep = json.loads(report.read_text())
        assert rep["success"] and all(not s["collisions"] for s in rep["steps"])
        motions.append([round(s["execution_s"], 9) for s in rep["steps"]])
    assert motions[0] == motions[1]
    r = subprocess.run([sys.executable, "-m", "executor.cli", "run", "tasks/crossing.task", "--search", "compiled", "--collision", "coal"],
                       cwd=root, capture_output=True, text=True, timeout=600)  # fmt: skip
    assert r.returncode == 2 and "needs --planner RRTConnect and --collision fast" in r.stderr and "Traceback" not in r.stderr

"""A second robot end to end (issue 13, items 1-2 in part): two Franka Emika Panda arms on a stand."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from executor.cli import main
from executor.load import load_task
from robots.collision import CollisionChecker
from robots.kinematics import Kinematics
from robots.scene import load_scene
from robots.spec import load_robot

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "tasks/scenes/panda/cubes.yaml"
TASK = ROOT / "tasks/panda/cubes.task"


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda_dual")


def test_profile_and_model(panda):
    assert panda.arm_groups == ("left_arm", "right_arm") and len(panda.joint_names) == 18
    assert {a.ik for a in panda.arms.values()} == {"dls"}  # not shoulder-elbow-wrist: the numerical IK
    np.testing.assert_allclose(panda.acceleration[panda.indices("right_arm")], [15, 7.5, 10, 12.5, 15, 20, 20])
    assert panda.velocity[panda.indices("left_arm")][4] == pytest.approx(2.61)
    q = panda.configuration("ready")
    assert not panda.limit_violations(q)
    # the fingers are prismatic: metres, not degrees
    np.testing.assert_allclose(panda.hand_configuration("left_hand", "open"), [0.04, 0.04])
    # [FE]'s ready pose: the TCP 0.3069 m in front of the base, 0.4869 m above it, pointing down
    tcp = Kinematics(panda).tcp_pose(q, "right")
    np.testing.assert_allclose(tcp.translation, [0.3069, -0.30, 0.80 + 0.4869], atol=2e-3)
    assert tcp.rotation[2, 2] == pytest.approx(-1.0)


def test_ready_is_free_in_its_scene(panda):
    scene = load_scene(SCENE)
    chk = CollisionChecker(panda, scene, scene.initial_state({}), wall=False)
    assert chk.is_free(panda.configuration(scene.start)), chk.contacts(panda.configuration(scene.start))


def test_the_self_collision_model_is_frankas(panda):
    """Issue 24.6: the links carry Franka's coarse self-collision capsules and an arm is checked
    against itself where Franka's matrix checks it (links 0-2 against 5-7, 3 against 7, the
    hand and fingers against 0-3). Of 2,000 random configurations of one arm, at the profile's
    10 mm padding, 4.9 % self-collide, where our capsules from joint to joint made it 21.6 %
    (the forearm against the hand in 18 %: a real Panda moves there freely)."""
    import itertools

    from robots.panda_dual.generate_urdf import SC_CAPSULES

    scene = load_scene(SCENE)
    chk = CollisionChecker(panda, scene, scene.initial_state({}), wall=False, moving=["left_arm"])
    radii = sorted(round(g.geometry.radius, 4) for g in chk.geometry_model.geometryObjects if g.name.startswith("left_link"))
    assert radii == sorted(round(r + panda.padding_m, 4) for caps in SC_CAPSULES for _, _, r, _ in caps)
    checked = {frozenset((f"left_link{a}", f"left_link{b}")) for a, b in itertools.product((0, 1, 2), (5, 6, 7))} | {frozenset(("left_link3", "left_link7"))}
    checked |= {frozenset((h, f"left_link{a}")) for h in ("left_hand", "left_finger_1_link", "left_finger_2_link") for a in range(4)}
    rng = np.random.default_rng(7)
    idx = panda.indices("left_arm")
    q = panda.configuration("ready")
    hit = 0
    for _ in range(2000):
        q[idx] = rng.uniform(panda.lower[idx], panda.upper[idx])
        own = [c for c in chk.contacts(q) if c.a.startswith("left_") and c.b.startswith("left_")]
        assert all(frozenset((c.a, c.b)) in checked for c in own), own
        hit += bool(own)
    assert hit / 2000 < 0.08


def test_grasps_fit_the_pandas_hand(panda):
    """The profile's grasp height puts the TCP between the fingertips around the cube."""
    from executor.goals import arm_goal
    from executor.regions import regions_for

    task = load_task(TASK)
    op = task.graph.ops[0]
    q = panda.configuration("ready")
    kin = Kinematics(panda)
    goal = arm_goal(op, panda, task.scene, task.scene.initial_state({}), q, q, kin, regions_for(panda, task.scene))
    cube = task.scene.object(op.object)
    heights = {round(p.position[2] - cube.pose.position[2], 6) for p in goal.poses}
    assert 0.035 in heights


@pytest.mark.parametrize(
    "name, strategy, used",
    [
        ("cubes", "auto", {"parallel", "joint"}),
        ("cubes", "sequential", {"sequential"}),
        ("crossing", "auto", {"parallel", "joint", "sequential"}),
        ("logo", "auto", {"parallel", "joint", "sequential"}),
    ],
)
def test_the_pandas_run_their_tasks(tmp_path, name, strategy, used):
    """The cube, crossing and logo-like tasks on the dual Panda: success, 0 collisions, and all
    three strategies where the scene calls for them (issue 13.2)."""
    report = tmp_path / "r.json"
    assert main(["run", str(ROOT / f"tasks/panda/{name}.task"), "--seed", "1", "--strategy", strategy, "--report", str(report)]) == 0
    data = json.loads(report.read_text())
    assert data["success"] and all(s["status"] == "ok" and not s["collisions"] for s in data["steps"])
    assert {s["strategy"] for s in data["steps"]} == used


def test_bench_tasks_takes_a_robot(tmp_path):
    out = tmp_path / "t.json"
    assert main(["bench", "tasks", "--robot", "panda_dual", "--tasks", "panda/cubes", "--strategies", "auto", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["panda/cubes.auto.success"] == 1.0
    assert main(["bench", "tasks", "--robot", "no_such_robot"]) == 2


def test_bench_planning_has_panda_cases_where_the_straight_line_collides(tmp_path):
    """Issue 24: bench planning's Panda one-arm problems (our own scenes: pillars, a shelf, a wall
    of posts, compartments, pillars under a bar): the straight line from start to goal collides
    in each, every one is solved, and the figures say where a request's time went."""
    from types import SimpleNamespace

    from executor.bench import planning
    from planners.smoothing import segment_states

    cases = [c for c in planning.CASES if c.robot == "panda_dual"]
    assert [c.name for c in cases] == ["panda_pillars", "panda_shelf", "panda_posts", "panda_compartments", "panda_pillars_posts"]
    args = SimpleNamespace(resolution=1.0, deadline=None, planner="RRTConnect", seed=1, search_only=False, backend="fast", runs=1)
    ctx = planning._Ctx(load_robot("panda_dual"))
    for case in cases:
        (req,) = next(case.make(ctx, case, 1, np.random.default_rng(1), args))
        planner = ctx.planners[case.scene]
        chk = planner.checker(req)
        idx = ctx.spec.indices("right_arm")
        goal = planner._ik["right"].solve(req.start, req.goal.poses["right"][0].to_se3(), collision_free=chk.is_free, max_solutions=1)
        assert goal.found, case.name
        q = req.start.copy()

        def free(x, q=q, idx=idx, chk=chk):
            q[idx] = x
            return chk.is_free(q)

        assert not all(free(x) for x in segment_states(req.start[idx], goal.best, np.radians(1.0))), case.name
    figures_json = tmp_path / "p.json"
    assert main(["bench", "planning", "--cases", ",".join(c.name for c in cases), "--runs", "2", "--collision", "fast", "--json", str(figures_json)]) == 0
    figures = json.loads(figures_json.read_text())
    for case in cases:
        assert figures[f"{case.name}.fast.success_rate"] == 1.0  # the fast core's figures
        parts = sum(figures[f"{case.name}.fast.median_{k}"] for k in planning.PIECES if k != "timing_s")
        assert 0 < parts <= figures[f"{case.name}.fast.median_plan_smooth_s"] * 1.5

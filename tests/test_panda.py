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

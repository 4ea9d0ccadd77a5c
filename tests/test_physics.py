"""Physics (issue 21): the generated MuJoCo model, the compliance model against it, friction
grasps that hold and ones that do not, contacts the plan did not intend, determinism, and
the messages for what physics needs and a robot or scene lacks. Runs are short tasks in the
hand-off scene; the whole DLR logo in physics is one slow test."""

from __future__ import annotations

import math
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from executor.cli import main
from executor.load import load_task
from executor.physics import PhysicsSimulator, physics_task, placement_error
from executor.runner import Runner
from executor.settings import RunSettings
from planners.approach import APPROACH_M
from robots.compliance import Compliance
from robots.errors import InputFileError
from robots.kinematics import Kinematics
from robots.mjcf import build, empty_scene, settle
from robots.scene import load_scene
from robots.spec import load_robot
from robots.world import Pose

ROOT = Path(__file__).resolve().parent.parent
HANDOFF = ROOT / "tasks" / "scenes" / "handoff.yaml"
LOGO = ROOT / "tasks" / "scenes" / "dlr_logo.yaml"  # its start (table 5.2) keeps the fingers out of the cubes
LIFT = "grab left cube_9\nmove left to (0.40, 0.60, 0.95)\n"


def _task(tmp_path: Path, body: str, scene: Path = LOGO, name: str = "t.task"):
    path = tmp_path / name
    path.write_text(f'scene "{scene}"\nstart cubes_5_2\n{body}')
    return physics_task(load_task(path))


def _physics_run(task, **kw):
    sim = PhysicsSimulator(task.spec, task.scene, math.radians(1.0), **kw)
    runner = Runner(task, RunSettings(approach_m=APPROACH_M), simulator=sim)
    return runner, sim, runner.run()


@pytest.mark.parametrize("robot", ["justin", "panda_dual"])
def test_generated_model_equals_urdf_and_profile(robot):
    spec = load_robot(robot)
    pm = build(spec, empty_scene(spec), {}, spec.neutral())
    m = pm.model
    urdf_mass = sum(float(spec.model.inertias[j].mass) for j in range(1, spec.model.njoints))
    assert math.isclose(float(m.body_mass[1:].sum()), urdf_mass, rel_tol=1e-6)
    for k, name in enumerate(spec.joint_names):
        j = m.joint(name).id
        assert np.allclose(m.jnt_range[j], [spec.lower[k], spec.upper[k]])
        a = pm.actuator[k]
        assert m.actuator_gainprm[a, 0] == pytest.approx(spec.physics.stiffness[k])  # the servo is the joint's spring
        assert m.actuator_biasprm[a, 2] < 0  # ... damped
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST and m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    if spec.couplings:  # the coupled joint has its own servo, commanded by the coupling (Justin's chest)
        task_like = PhysicsSimulator(spec, load_scene(ROOT / "tasks/scenes/dlr_logo.yaml"), 0.02)
        q = spec.configuration("cubes_5_2")
        q[spec.joint_index("torso_2")] += 0.1
        cmd = task_like._command(q, type("W", (), {"state": type("S", (), {"attachments": {}})()})())
        c = spec.couplings[0]
        expected = c.gain * sum(q[spec.joint_index(s)] for s in c.sources)
        assert cmd[spec.joint_index(c.joint)] == pytest.approx(expected + task_like.compliance.compensation(spec.apply_couplings(q))[spec.joint_index(c.joint)])


def test_compliance_model_predicts_mujoco_within_a_millimetre():
    spec = load_robot("justin")
    model, kin = Compliance(spec), Kinematics(spec)
    rng = np.random.default_rng(3)
    q = spec.configuration("cubes_5_2")
    for _ in range(3):
        for a in spec.arms.values():
            idx = spec.indices(a.group)
            q[idx] = np.clip(spec.configuration("cubes_5_2")[idx] + rng.uniform(-0.4, 0.4, len(idx)), spec.lower[idx], spec.upper[idx])
        settled, predicted = settle(spec, q, seconds=2.0), model.stands_at(q)
        for side in spec.arms:
            assert np.linalg.norm(kin.tcp_pose(settled, side).translation - kin.tcp_pose(predicted, side).translation) < 1e-3
        sag = np.linalg.norm(kin.tcp_pose(settled, "left").translation - kin.tcp_pose(q, "left").translation)
        compensated = settle(spec, q + model.compensation(q), seconds=2.0)
        assert sag > 2e-3  # the robot does sag ...
        assert np.linalg.norm(kin.tcp_pose(compensated, "left").translation - kin.tcp_pose(q, "left").translation) < 2e-3  # ... and compensation removes it


def test_a_cube_held_ten_seconds_slips_less_than_a_millimetre(tmp_path):
    task = _task(tmp_path, LIFT)
    runner, sim, report = _physics_run(task)
    assert report.success, report.steps[-1].message
    held = sim.hold(runner.world, 10.0)
    assert held.ok and held.physics["slip_mm"]["cube_9"] < 1.0
    grasp = runner.world.state.attachments["left"]  # the world measured after: the hand still holds it
    assert grasp.object == "cube_9"
    assert report.physics["compensate"] and report.physics["realtime_factor"] > 0
    steps = report.steps
    assert steps[0].physics["contacts"] == [] and steps[1].physics["tcp_error"]["left"]["max_mm"] < 10.0


def _weak_profile(tmp_path: Path) -> Path:
    """Justin with fingers that press with 0.1 N m at most (0.6 N at a fingertip: less than a held cube weighs)."""
    raw = yaml.safe_load((ROOT / "robots/justin/profile.yaml").read_text())
    raw["urdf"] = str(ROOT / "robots/justin/justin.urdf")
    raw["physics"]["force_limit"] = {"left_hand": 0.1, "right_hand": 0.1}
    path = tmp_path / "weak.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def _scene_with(tmp_path: Path, name: str, change) -> Path:
    raw = yaml.safe_load(LOGO.read_text())
    change(raw)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(raw))
    return path


def test_a_hand_that_squeezes_too_weakly_drops_the_cube_and_the_step_fails_saying_so(tmp_path):
    weak = _weak_profile(tmp_path)
    scene = _scene_with(tmp_path, "weak_scene.yaml", lambda raw: raw.update(robot=str(weak)))
    task = _task(tmp_path, LIFT, scene)
    _, _, report = _physics_run(task)
    assert not report.success
    failed = report.steps[-1]
    assert failed.status == "failed" and failed.index == 1  # the grab held nothing worth a carry: the lift fails
    assert re.search(r"cube_9 dropped from the left hand at t = [\d.]+ s: \d+ mm off its grasp", failed.message), failed.message


def test_the_weld_ablation_holds_what_the_weak_hand_drops_and_says_so(tmp_path, capsys):
    """The ideal grasp (``--grasp weld``) is an ablation: the object is welded to the hand at the
    grab, whatever the fingers do -- the same too-weak hand carries the cube; the report and
    the end-of-run table say the grasps were welded."""
    weak = _weak_profile(tmp_path)
    scene = _scene_with(tmp_path, "weak_scene.yaml", lambda raw: raw.update(robot=str(weak)))
    task = _task(tmp_path, LIFT, scene)
    _, _, report = _physics_run(task, grasp="weld")
    assert report.success, [s.message for s in report.steps]
    assert report.physics["grasp"] == "weld" and max(report.steps[-1].physics["slip_mm"].values()) < 1.0
    path = tmp_path / "t.task"
    assert main(["run", str(path), "--sim", "physics", "--grasp", "weld", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert "ideal grasps: objects welded to the hand (an ablation)" in out
    assert main(["run", str(path), "--grasp", "weld"]) == 2  # an option of physics only
    assert "--grasp weld needs --sim physics" in capsys.readouterr().err


def test_a_table_higher_than_planned_is_an_unintended_contact_naming_the_link_and_the_time(tmp_path):
    def raise_table(raw):  # the main table 2 cm higher, with what stands on it; no slots
        for o in raw["obstacles"]:
            if o["name"] == "table":
                o["box"]["size"][2] += 0.02
                o["pose"]["z"] += 0.01
        for o in raw["objects"]:
            if o["name"] in ("cube_9", "cube_13"):  # on the corners the side tables share with it
                o["pose"]["z"] += 0.02
        raw["slots"] = []
    raised = load_scene(_scene_with(tmp_path, "raised.yaml", raise_table))
    task = _task(tmp_path, "move left to (0.60, 0.30, 0.836)\n")  # open fingertips 1.5 cm above the planned table top
    _, _, planned = _physics_run(task)
    assert planned.success and planned.steps[0].physics["contacts"] == []
    _, _, report = _physics_run(task, physics_scene=raised)
    contacts = report.steps[0].physics["contacts"]
    assert contacts, report.steps[0].physics
    assert all(c["other"] == "obstacle:table" and c["link"].startswith("left_f") for c in contacts)
    assert 0.0 < contacts[0]["t_s"] <= report.steps[0].t_end_s + 1.0
    assert "contact at t = " in "\n".join(__import__("executor.report_text", fromlist=["physics_lines"]).physics_lines(report))


def test_same_seed_same_physical_result(tmp_path):
    task = _task(tmp_path, LIFT + "place left cube_9 at D1\n")
    results = []
    for _ in range(2):
        runner, _, report = _physics_run(task)
        assert report.success, report.steps[-1].message
        results.append((report.physics["placements"], [s.physics for s in report.steps], runner.world.q.copy(),
                        {n: p.position for n, p in runner.world.state.objects.items()}))  # fmt: skip
    assert results[0][0] == results[1][0] and results[0][1] == results[1][1]
    assert np.array_equal(results[0][2], results[1][2]) and results[0][3] == results[1][3]
    assert results[0][0]["cube_9"]["error_mm"] < 5.0  # placed where it was meant to go


def test_placement_error_counts_symmetries_and_the_turns_a_place_may_choose():
    scene = load_scene(LOGO)
    target = Pose.from_xyz_yaw(0.5, 0.3, 0.766)
    assert placement_error(scene, "cube_9", Pose.from_xyz_yaw(0.5, 0.3, 0.766, math.radians(90)), target) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert placement_error(scene, "cube_9", Pose.from_xyz_yaw(0.5, 0.3, 0.766, math.radians(30)), target)[1] == pytest.approx(0.0, abs=1e-9)
    e_m, e_rad = placement_error(scene, "cube_9", Pose.from_xyz_yaw(0.503, 0.304, 0.766, math.radians(5)), target)
    assert e_m == pytest.approx(0.005) and math.degrees(e_rad) == pytest.approx(5.0)


def test_what_physics_lacks_is_one_message(tmp_path, capsys):
    raw = yaml.safe_load((ROOT / "robots/justin/profile.yaml").read_text())
    raw["urdf"] = str(ROOT / "robots/justin/justin.urdf")
    del raw["physics"]
    (tmp_path / "rigid.yaml").write_text(yaml.safe_dump(raw))
    no_physics = _scene_with(tmp_path, "rigid_scene.yaml", lambda r: r.update(robot=str(tmp_path / "rigid.yaml")))
    task = _task(tmp_path, LIFT, no_physics, "a.task")
    with pytest.raises(InputFileError, match="no physics: section"):
        PhysicsSimulator(task.spec, task.scene, 0.02)
    assert main(["run", str(tmp_path / "a.task"), "--sim", "physics"]) == 1
    err = capsys.readouterr().err
    assert "no physics: section" in err and "Traceback" not in err

    def massless(r):
        r["object_types"] = {"brick": {"box": {"size": [0.06, 0.06, 0.06]}, "grasps": [{"kind": "top", "height": 0.085}]}}
        r["objects"][0]["type"] = "brick"
    brick = _scene_with(tmp_path, "brick.yaml", massless)
    task = _task(tmp_path, LIFT, brick, "b.task")
    with pytest.raises(InputFileError, match=r"object type brick .* has no mass or friction"):
        PhysicsSimulator(task.spec, task.scene, 0.02)

    raw = yaml.safe_load((ROOT / "robots/justin/profile.yaml").read_text())
    raw["urdf"] = str(ROOT / "robots/justin/justin.urdf")
    del raw["physics"]["stiffness"]["head"]
    (tmp_path / "headless.yaml").write_text(yaml.safe_dump(raw))
    with pytest.raises(InputFileError, match=r"physics.stiffness: no value for head_pan, head_tilt"):
        load_robot(tmp_path / "headless.yaml")


def test_physics_options_need_physics(tmp_path, capsys):
    path = tmp_path / "t.task"
    path.write_text(f'scene "{LOGO}"\nstart cubes_5_2\n{LIFT}')
    assert main(["run", str(path), "--no-compensate"]) == 2
    assert "--no-compensate needs --sim physics" in capsys.readouterr().err
    assert main(["run", str(path), "--sim", "physics", "--plan-ahead"]) == 2
    assert "--plan-ahead" in capsys.readouterr().err


def test_robot_sag_and_mjcf(tmp_path, capsys):
    assert main(["robot", "--sag", "cubes_5_2"]) == 0
    out = capsys.readouterr().out
    assert "torso_4" in out and re.search(r"left .*\(\s*-1\.0,\s*-0\.2,\s*-9\.5;\s*9\.6\)", out), out
    xml = tmp_path / "justin.xml"
    assert main(["robot", "--mjcf", str(xml), "--scene", str(HANDOFF)]) == 0
    model = mujoco.MjModel.from_xml_path(str(xml))
    assert model.nu == load_robot("justin").nq and model.nbody > 40
    assert main(["robot", "--sag", "nowhere"]) == 2


def test_bench_compliance_figures(tmp_path):
    out = tmp_path / "c.json"
    assert main(["bench", "compliance", "--configurations", "2", "--sweep", "3", "--json", str(out)]) == 0
    import json

    f = json.loads(out.read_text())
    assert f["prediction_max_error_mm"] < 1.0
    assert 20.0 <= f["sag_arms_forward_uncompensated_mm"] <= 40.0 and f["sag_arms_forward_compensated_mm"] <= 2.0
    assert f["torso4_linearity_deg"] < 0.07


@pytest.mark.slow
def test_dlr_logo_in_physics():
    task = physics_task(load_task(ROOT / "tasks" / "dlr_logo.task"))
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert sum("dropped" in s.message for s in report.steps) == 0
    assert sum(len(s.physics["contacts"]) for s in report.steps) == 0
    placed = report.physics["placements"]
    assert len(placed) == 22 and max(e["error_mm"] for e in placed.values()) < 10.0


def test_a_parallel_gripper_takes_a_cube_square_to_its_faces_and_holds_it_in_physics():
    """The Panda's fingers open 8 cm; a 6 cm cube is 8.5 cm across its diagonal: a grasp at
    45 deg to its faces lands the fingers on its top (it did, in physics, before the profile's
    ``grasp_yaw_step_deg``). Its grasps are square to the faces, and its cube task runs."""
    task = physics_task(load_task(ROOT / "tasks" / "panda" / "cubes.task"))
    from robots.grasping import hand_grasp_poses

    cube = task.scene.object("cube_l2")
    yaws = []
    for p in hand_grasp_poses(task.spec, cube):
        R = cube.pose.to_se3().rotation.T @ p.to_se3().rotation  # the grasp in the cube's frame
        yaws.append(math.degrees(math.atan2(R[1, 0], R[0, 0])) % 90.0)
    assert yaws and all(min(y, 90.0 - y) < 1e-6 for y in yaws)
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    placed = report.physics["placements"]
    assert len(placed) == 4 and max(e["error_mm"] for e in placed.values()) < 5.0


def test_the_tray_is_an_open_box_in_physics_and_two_hands_carry_it_by_its_walls():
    """The tray's physics model is a base and four walls (its mass spread over them) inside the
    box planning sees; both hands pinch a wall each and carry it (a closed chain through
    contacts); each hand's grasp is its own (one object, two grasps: a drop check that
    compared one hand's grasp with the other's failed every carry at its first sample)."""
    task = physics_task(load_task(ROOT / "tasks" / "tray.task"))
    pm = build(task.spec, task.scene, {n: o.pose for n, o in task.scene.objects.items()}, task.spec.configuration("crossing_5_5"))
    parts = [g for g in range(pm.model.ngeom) if pm.owner[g] == ("object", "tray_1")]
    assert len(parts) == 5
    assert math.isclose(float(pm.model.body_mass[pm.model.body("object:tray_1").id]), task.scene.object("tray_1").type.mass_kg, rel_tol=1e-9)
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert report.physics["placements"]["tray_1"]["error_mm"] < 5.0
    assert sum("dropped" in s.message for s in report.steps) == 0


def test_the_crossed_swap_runs_in_physics_its_validated_pair_moved_onto_the_measured_cubes():
    """Each hand takes the cube the other just put down: physics moved both cubes by a few mm
    since validation, so the validated pair no longer reaches them, and the planner's own goal
    set judges each arm where the other stands now -- on the other's cube. The validated pair,
    moved onto the cubes as measured, is the step's last try (StepContext.goals)."""
    task = physics_task(load_task(ROOT / "tasks" / "swap_cross.task"))
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert report.steps[2].strategy == "joint" and "moved onto the object as measured" in report.steps[2].message
    assert all(e["error_mm"] < 5.0 for e in report.physics["placements"].values())


def test_an_end_whose_hand_cannot_back_off_names_the_joint_at_its_limit():
    """A place 0.28 m beside Justin's body with the hand straight down: the elbow stands 2.4 deg
    from its limit, so the hand cannot rise straight up at all; the failure says which joint."""
    from planners import approach

    spec = load_robot("justin")
    kin = Kinematics(spec)
    q = spec.configuration("crossing_5_5")
    idx = spec.indices(spec.arm("left").group)
    q[idx] = np.radians([-21.6, -83.8, -31.0, 117.6, -79.7, -44.8, 75.7])
    ends = approach.ends(spec, kin, q.copy(), idx, q[idx].copy(), [q[idx].copy()], lambda x: True, lambda x: ["left"],
                         lambda a, b: True, lambda a, b: True, APPROACH_M)  # fmt: skip
    assert not ends.goals
    assert any("cannot move straight back at all" in n and "left_arm_4" in n for n in ends.notes), ends.notes


def test_a_place_prefers_goals_whose_straight_piece_the_open_hand_can_leave():
    """The motion after a place departs along the place's straight piece with the hand opened:
    a goal whose piece ends where the open hand touches a neighbour (cubes_22's l2 place, near
    the elbow's limit: the hand rises only 3.5 cm, its open fingers over cube_9) comes only
    where no other does, and then the ends say so (the planner refuses a validated goal so)."""
    from planners import approach

    spec = load_robot("justin")
    kin = Kinematics(spec)
    q = spec.configuration("cubes_5_2")
    idx = spec.indices(spec.arm("left").group)
    g1, g2 = q[idx].copy(), q[idx] + np.radians([0, 0, 0, 0, 0, 0, 30.0])  # the hand turned about its axis

    def nearer_g2(a):  # the back-off keeps the turn
        return abs(a[6] - g2[6]) < abs(a[6] - g1[6])

    def ends(leaves):
        return approach.ends(spec, kin, q.copy(), idx, q[idx].copy(), [g1, g2], lambda x: True, lambda x: ["left"],
                             lambda a, b: True, lambda a, b: True, APPROACH_M, None, leaves)  # fmt: skip

    both = ends(None)
    assert both.goal_of == [0, 1] and not both.stuck_after
    one = ends(nearer_g2)
    assert one.goal_of == [1] and not one.stuck_after
    none = ends(lambda a: False)
    assert none.goal_of == [0, 1] and none.stuck_after and not none.notes


@pytest.mark.slow
def test_cubes_22_runs_in_physics():
    """The 22 cubes of thesis 5.2.1 in physics: a place near the body leaves the hand a straight
    way out its open fingers can take (it failed at step 4 before: no departure)."""
    task = physics_task(load_task(ROOT / "tasks" / "cubes_22.task"))
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert sum("dropped" in s.message for s in report.steps) == 0
    placed = report.physics["placements"]
    assert len(placed) == 22 and max(e["error_mm"] for e in placed.values()) < 10.0


@pytest.mark.slow
def test_the_hand_over_runs_in_physics_the_receiver_closing_before_the_giver_lets_go():
    """tasks/handoff.task in physics: the receiving hand's open fingers pass the giver's nearer
    than the planning padding allows, so the meeting is a close one (its last piece and the
    giver's way out straight, checked every millimetre); the receiver closes on the cube while
    the giver still holds it (at once, the cube fell between them), and the cube, its frame
    relabelled by the face the receiver took, is put down upright."""
    task = physics_task(load_task(ROOT / "tasks" / "handoff.task"))
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    handover = next(s for s in report.steps if s.op.startswith("handover"))
    assert "closer than the planning padding allows" in handover.reason
    placed = report.physics["placements"]
    assert set(placed) == {"cube_l1", "cube_l2", "cube_r1", "cube_r2"} and max(e["error_mm"] for e in placed.values()) < 5.0


def test_an_object_taken_again_leaves_the_placement_table(tmp_path):
    """Where an object was put no longer counts once a hand takes it again."""
    task = _task(tmp_path, "grab left cube_9\nplace left cube_9 at (0.40, 0.45, 0.766)\ngrab left cube_9\n")
    _, _, report = _physics_run(task)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert report.physics["placements"] == {}

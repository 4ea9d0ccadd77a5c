"""Two hands on one object (issue 12): ownership rules, the hand-over, the closed-chain carry.

The language's rules are checked on the lowering; the hand-over and the carry on the
planner and the simulator (real IK, real collision checks, the simulator's own chain
measurement) and end to end through ``bimanual run`` on tasks/handoff.task and
tasks/tray.task. The scripts with one mistake each are under tests/dsl/invalid/ (48-57).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from dsl.graph import OpKind
from dsl.lower import lower
from dsl.parser import parse
from executor.coupled import CHAIN_TOLERANCE, CoupledError, CoupledPlanner
from executor.coupled import apply as apply_coupled
from executor.predict import CheckerCache
from executor.sceneinfo import scene_info
from executor.simulator import execute
from executor.world import World
from robots.kinematics import Kinematics
from robots.scene import load_scene
from robots.world import Attachment, Pose

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "tests" / "scenes" / "two_hands.yaml"


@pytest.fixture(scope="module")
def two_hands():
    return load_scene(SCENE)


def _lower(spec, scene, body: str):
    return lower(parse(f'scene "x.yaml"\n{body}', "t.task"), scene_info(scene, spec))


def _errors(diags):
    return [d.message for d in diags if d.severity == "error"]


# -- the language's ownership rules ------------------------------------------------------------------
def test_an_object_moves_many_times_and_a_freed_slot_is_filled_again(spec, two_hands):
    graph, diags = _lower(spec, two_hands, "grab left cube_l\nplace left cube_l at spot_l\ngrab left cube_l\nplace left cube_l at spot_r\n"
                          "grab right cube_r\nplace right cube_r at spot_l\n")  # fmt: skip
    assert _errors(diags) == [] and len(graph.steps) == 6
    # an object edge links each place to the next grab of the same object
    assert sum(e.kind == "object" for e in graph.edges) == 1
    _, diags = _lower(spec, two_hands, "grab left cube_l\nplace left cube_l at spot_l\ngrab right cube_r\nplace right cube_r at spot_l\n")
    assert _errors(diags) == ["slot spot_l is filled twice (first on line 3)"]


def test_grab_of_what_the_other_hand_holds(spec, two_hands):
    _, diags = _lower(spec, two_hands, "grab left cube_l\ngrab right cube_l\n")
    assert _errors(diags) == ["cube_l is held by the left hand (grabbed on line 2)"]


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("handover cube_l from left to right\n", "the left hand does not hold cube_l (it is empty): it has nothing to hand over"),
        ("grab right cube_l\nhandover cube_l from left to right\n", "the left hand does not hold cube_l (it is empty)"),
        ("grab left cube_l\ngrab right cube_r\nhandover cube_l from left to right\n", "the right hand cannot take cube_l: it holds cube_r"),
        ("grab left cube_l\ngrab_both tray_1\n", "grab_both needs both hands free: the left hand already holds cube_l"),
        ("grab right cube_r\ngrab_both tray_1\n", "grab_both needs both hands free: the right hand already holds cube_r"),
        ("grab_both tray_1\ngrab left cube_l\n", "the left hand already holds tray_1"),
        ("grab_both tray_1\nhandover tray_1 from left to right\n", "tray_1 (a tray) is carried with both hands: it is not handed over"),
        ("grab_both tray_1\nplace right tray_1 at tray_spot\n", "tray_1 is held by both hands: one hand cannot put it down"),
        ("place_both tray_1 at tray_spot\n", "place_both tray_1: the left hand does not hold it (it is empty)"),
        ("grab_both tray_1\nplace_both tray_1 at tray_spot\ngrab_both tray_1\nplace_both tray_1 at tray_spot\nplace_both tray_1 at tray_spot\n",
         "place_both tray_1: the left hand does not hold it (it is empty)"),
    ],
)  # fmt: skip
def test_ownership_rules(spec, two_hands, body, message):
    _, diags = _lower(spec, two_hands, body)
    errors = _errors(diags)
    assert len(errors) == 1 and errors[0].startswith(message), errors


def test_a_hand_over_moves_the_object_to_the_other_hand(spec, two_hands):
    graph, diags = _lower(spec, two_hands, "grab left cube_l\nhandover cube_l from left to right\nplace right cube_l at spot_r\n")
    assert _errors(diags) == []
    step = graph.steps[1]
    assert step.coupled and step.two_arm and {(o.kind, o.arm) for o in step.ops} == {(OpKind.GIVE, "left"), (OpKind.TAKE, "right")}
    assert step.describe() == "handover cube_l from left to right"
    # the tray: both hands, then free again (a slot its carry filled is freed by the next grab_both)
    graph, diags = _lower(
        spec, two_hands, "grab_both tray_1\nplace_both tray_1 at tray_spot\ngrab_both tray_1\nplace_both tray_1 at tray_spot\n"
    )
    assert _errors(diags) == [] and [s.describe() for s in graph.steps][:2] == ["grab_both tray_1", "place_both tray_1 at tray_spot"]


def test_the_formatter_keeps_the_new_statements():
    from dsl.formatter import format_program

    text = ('scene "x.yaml"\n\nhandover cube_1 from left to right at (0.5, 0, 1.0) within 4 s\ngrab_both tray_1\n'
            "place_both tray_1 at (0.8, 0, 0.766, 90 deg)\nplace_both tray_1 at tray_spot\n")  # fmt: skip
    assert format_program(parse(text, "t.task")) == text


# -- the hand-over, validated ----------------------------------------------------------------------------
def _validate_json(task: Path, *extra: str) -> dict:
    r = subprocess.run(
        [sys.executable, "-m", "executor.cli", "validate", str(task), "--json", *extra], cwd=ROOT, capture_output=True, text=True
    )
    assert "Traceback" not in r.stderr
    return json.loads(r.stdout)


def test_handoff_validates_with_the_transfer_and_who_holds_what():
    v = _validate_json(ROOT / "tasks" / "handoff.task")
    assert v["valid"], v["errors"]
    over = [s for s in v["steps"] if s.get("two_hands", {}).get("kind") == "handover"]
    assert len(over) == 1
    h = over[0]
    assert h["strategy"] == "joint" and "never parallel" in h["reason"]
    assert h["two_hands"]["giver"] == "left" and h["two_hands"]["receiver"] == "right" and h["two_hands"]["backs_off"]
    before = v["steps"][h["index"] - 1]["holds"]
    assert before == {"left": "cube_r1"} and h["holds"] == {"right": "cube_r1"}
    # every cube is moved twice before the hand-over
    grabs = [s["op"] for s in v["steps"] if s["op"].startswith("grab")]
    for cube in ("cube_l1", "cube_l2", "cube_r1", "cube_r2"):
        assert sum(cube in g for g in grabs) >= 2


def test_a_forced_strategy_does_not_split_a_hand_over():
    v = _validate_json(ROOT / "tasks" / "handoff.task", "--strategy", "parallel")
    h = next(s for s in v["steps"] if s.get("two_hands", {}).get("kind") == "handover")
    assert h["strategy"] == "joint" and "--strategy parallel does not apply" in h["reason"]


def test_the_moment_of_transfer_is_checked_with_the_object_in_both_hands(spec, scenes):
    """A meeting point inside the table: no pose where both hands hold the cube is free."""
    scene = scenes["crossing"]
    planner = CoupledPlanner(spec, scene, CheckerCache(spec, scene))
    world = _holding(spec, scene, planner, "cube_left", "left")
    c = planner.handover(world, "cube_left", "left", "right", None)
    state = world.fork()
    apply_coupled(spec, scene, planner.kin, state, c)
    assert state.state.held_by("right") == "cube_left" and state.state.held_by("left") is None
    # the relabelled frame keeps the receiver's grasp one of the type's own: a later place is upright
    R = state.state.attachments["right"].tcp_T_object.to_se3().rotation
    assert abs(R[2, 2] + 1.0) < 1e-9 or abs(abs(R[2, 2]) - math.cos(math.radians(25))) < 1e-6
    with pytest.raises(CoupledError, match="lies inside table"):  # issue 20.8: said as it is, not as unreachable
        planner.handover(world, "cube_left", "left", "right", (0.68, 0.0, 0.70, 0.0))
    with pytest.raises(CoupledError, match="no hand-over pose"):
        planner.handover(world, "cube_left", "left", "right", (1.60, 0.0, 1.0, 0.0))


def test_the_giver_backing_off_leaves_the_transfer_checker_pointed_at_the_transfer(spec, scenes):
    """A back-off checks the world after the giver let go; the moment of transfer (both hands on
    the object) must still be what the next receiver solution is checked in. Both came from one
    cache, so a failed back-off left the transfer's checker pointed at the back-off's world."""
    scene = scenes["crossing"]
    planner = CoupledPlanner(spec, scene, CheckerCache(spec, scene))
    world = _holding(spec, scene, planner, "cube_left", "left")
    c = planner.handover(world, "cube_left", "left", "right", None)
    state = world.state.copy()
    state.objects["cube_left"] = c.meet
    state.attachments["right"] = Attachment("cube_left", "right", c.receiver_grasp)
    both = planner.transfer_checkers.get(state, wall=False, moving=list(spec.arm_groups), allowed=())
    target = both.target_state
    q = world.q.copy()
    for side, arm_q in c.goal.items():
        q[spec.indices(spec.arm(side).group)] = arm_q
    planner._back_off(world, state, "cube_left", "left", q)
    assert both.target_state is target, "the back-off retargeted the transfer's checker"


def _holding(spec, scene, planner, obj, side):
    from dsl.ast import NO_SPAN
    from dsl.graph import Op
    from executor.goals import arm_goal
    from executor.predict import solve_goal
    from executor.regions import regions_for
    from executor.world import apply_op

    world = World(spec, scene, spec.configuration(scene.start))
    op = Op(0, OpKind.GRAB, side, NO_SPAN, object=obj)
    goal = arm_goal(op, spec, scene, world.state, world.q, world.q, planner.kin, regions_for(spec, scene))
    chk = CheckerCache(spec, scene).get(world.state, wall=False, moving=[spec.arm(side).group], allowed=goal.allowed)
    sols, _ = solve_goal(planner.ik, world, goal, chk)
    apply_op(spec, scene, planner.kin, world, op, sols[0])
    return world


# -- the closed chain ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(8))
def test_the_closed_chain_holds_on_random_carries(spec, two_hands, seed):
    """Random targets on the table: wherever the carry is planned, the simulator runs it clean and
    the hands keep their relative pose at every executed sample (measured here again by FK)."""
    rng = np.random.default_rng(seed)
    planner = CoupledPlanner(spec, two_hands, CheckerCache(spec, two_hands))
    world = World(spec, two_hands, spec.configuration(two_hands.start))
    x, y, yaw = rng.uniform(0.62, 0.85), rng.uniform(-0.15, 0.15), rng.uniform(60.0, 120.0)
    target = Pose.from_xyz_yaw(x, y, 0.766, math.radians(yaw))
    grab = planner.grab_both(world, "tray_1", then=target)
    apply_coupled(spec, two_hands, planner.kin, world, grab)
    try:
        c = planner.place_both(world, "tray_1", target)
    except CoupledError as exc:  # a target the arms cannot carry to is a reason, never a bad motion
        assert "no closed-chain carry of tray_1" in str(exc)
        return
    ex = execute(world.fork(), c.carry, math.radians(1.0), (("tray_1", "left"), ("tray_1", "right")))
    assert ex.ok, ex.problems or ex.collisions
    assert ex.chain_error is not None and ex.chain_error[0] < CHAIN_TOLERANCE[0] and ex.chain_error[1] < CHAIN_TOLERANCE[1]
    kin = Kinematics(spec)
    X = {s: world.state.attachments[s].tcp_T_object.to_se3() for s in spec.arms}
    q = world.q.copy()
    idx = [spec.joint_index(j) for j in c.carry.joint_names]
    for row in c.carry.positions:
        q[idx] = row
        a, b = kin.tcp_pose(q, "left") * X["left"], kin.tcp_pose(q, "right") * X["right"]
        assert np.linalg.norm(a.translation - b.translation) < 1e-6
        assert np.linalg.norm(pin.log3(a.rotation.T @ b.rotation)) < 1e-6
    # the tray ends where it was asked to, resting on the table
    apply_coupled(spec, two_hands, planner.kin, world, c)
    assert np.allclose(world.state.objects["tray_1"].position, target.position, atol=1e-6)


def test_most_random_carries_are_planned(spec, two_hands):
    """The property test above must not pass by failing every plan: most of its targets work."""
    ok = 0
    for seed in range(8):
        rng = np.random.default_rng(seed)
        planner = CoupledPlanner(spec, two_hands, CheckerCache(spec, two_hands))
        world = World(spec, two_hands, spec.configuration(two_hands.start))
        x, y, yaw = rng.uniform(0.62, 0.85), rng.uniform(-0.15, 0.15), rng.uniform(60.0, 120.0)
        target = Pose.from_xyz_yaw(x, y, 0.766, math.radians(yaw))
        apply_coupled(spec, two_hands, planner.kin, world, planner.grab_both(world, "tray_1", then=target))
        try:
            planner.place_both(world, "tray_1", target)
            ok += 1
        except CoupledError:
            pass
    assert ok >= 6


def test_a_broken_chain_is_caught_by_the_simulator(spec, two_hands):
    """One arm lags by a little: the simulator refuses the motion and says by how much."""
    planner = CoupledPlanner(spec, two_hands, CheckerCache(spec, two_hands))
    world = World(spec, two_hands, spec.configuration(two_hands.start))
    target = Pose.from_xyz_yaw(0.8, 0.0, 0.766, math.radians(90))
    apply_coupled(spec, two_hands, planner.kin, world, planner.grab_both(world, "tray_1", then=target))
    c = planner.place_both(world, "tray_1", target)
    from planners.trajectory import Trajectory

    lag = c.carry.positions.copy()
    right = [c.carry.joint_names.index(j) for j in spec.group(spec.arm("right").group)]
    lag[:, right[0]] += 0.004 * np.sin(np.linspace(0, np.pi, len(lag))) ** 2  # smooth, zero at both ends: within every limit
    broken = Trajectory(c.carry.joint_names, c.carry.times, lag, c.carry.velocities, c.carry.accelerations, c.carry.dt)
    ex = execute(world.fork(), broken, math.radians(1.0), (("tray_1", "left"), ("tray_1", "right")))
    assert not ex.ok and any("closed chain breaks" in p for p in ex.problems), ex.problems


# -- end to end ------------------------------------------------------------------------------------------------
def _run(task: str, tmp_path: Path, *extra: str) -> dict:
    report = tmp_path / f"{Path(task).stem}.json"
    r = subprocess.run([sys.executable, "-m", "executor.cli", "run", task, "--seed", "1", "--report", str(report), *extra],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)  # fmt: skip
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return {"report": json.loads(report.read_text()), "stdout": r.stdout}


def test_handoff_runs_to_success(tmp_path):
    out = _run("tasks/handoff.task", tmp_path)
    rep = out["report"]
    assert rep["success"] and all(s["status"] == "ok" and not s["collisions"] for s in rep["steps"])
    over = [s for s in rep["steps"] if s["transfer_t_s"] is not None]
    assert len(over) == 1 and over[0]["t_start_s"] < over[0]["transfer_t_s"] < over[0]["t_end_s"]
    assert over[0]["holds"] == {"right": "cube_r1"}
    assert "the object changed hands at t = " in out["stdout"]


def test_tray_runs_to_success_and_keeps_the_chain(tmp_path):
    for extra in ((), ("--plan-ahead",)):
        out = _run("tasks/tray.task", tmp_path, *extra)
        rep = out["report"]
        assert rep["success"] and all(s["status"] == "ok" and not s["collisions"] for s in rep["steps"])
        carry = next(s for s in rep["steps"] if s["op"].startswith("place_both"))
        assert carry["chain_error_mm"] is not None and carry["chain_error_mm"] < 1.0 and carry["chain_error_deg"] < 0.5
        assert rep["steps"][0]["holds"] == {"left": "tray_1", "right": "tray_1"} and carry["holds"] == {}
        assert "closed chain (both hands on one object) in 1 step" in out["stdout"]


def test_a_hand_over_that_cannot_be_done_is_a_validation_error_with_the_reason(tmp_path):
    """Justin's two hands cannot both hold the carafe (their fingers meet around it): said at the line."""
    task = tmp_path / "carafe.task"
    scene = (ROOT / "tasks" / "scenes" / "table_carafe.yaml").as_posix()
    task.write_text(f'scene "{scene}"\n\ngrab right carafe\nhandover carafe from right to left\n')
    v = _validate_json(task)
    assert not v["valid"]
    (err,) = [e for e in v["errors"] if e["line"] == 4]
    assert "no hand-over pose" in err["message"] and "collides" in err["message"], err

"""Issue 20: what a user's second hour found -- each class of problem, on our own inputs."""

from __future__ import annotations

from pathlib import Path

import pytest

from executor.load import load_task
from executor.predict import predict
from executor.runner import Runner
from executor.settings import RunSettings

ROOT = Path(__file__).resolve().parent.parent


def _run(path: Path, seed: int = 1):
    task = load_task(path)
    preds, diags = predict(task.graph, task.spec, task.scene)
    assert not [d for d in diags if d.severity == "error"], [d.message for d in diags]
    report = Runner(task, RunSettings(seed=seed), predictions=preds).run()
    return preds, report


def _swap_variant(tmp_path: Path, src: str, *, home: bool, using: str = "") -> Path:
    """The swap task, optionally with a `home` before the crossed grab and a forced strategy on it."""
    text = (ROOT / src).read_text()
    lines = text.splitlines()
    at = next(i for i, ln in enumerate(lines) if ln.startswith("move_both:") and "grab cube_r" in lines[i + 1] and i > 8)
    lines[at] = f"move_both using {using}:" if using else lines[at]
    if home:
        lines.insert(at, "home")
    out = tmp_path / Path(src).name
    body = "\n".join(lines) + "\n"
    # the copy lives elsewhere: its scene path is made absolute
    scene = body.split('scene "', 1)[1].split('"', 1)[0]
    body = body.replace(f'scene "{scene}"', f'scene "{(ROOT / src).parent / scene}"')
    out.write_text(body)
    return out


@pytest.mark.parametrize("src", ["tasks/swap_cross.task", "tasks/panda/swap_cross.task"], ids=["justin", "panda_dual"])
@pytest.mark.parametrize("home, using", [(False, ""), (True, ""), (False, "joint")], ids=["direct", "home_between", "using_joint"])
def test_crossed_swap_in_one_move_both_runs_as_predicted(tmp_path, src, home, using):
    """20.1: each arm's goal is judged where the other arm will be, not where it stands."""
    path = _swap_variant(tmp_path, src, home=home, using=using)
    preds, report = _run(path)
    assert report.success, [s.message for s in report.steps if s.status != "ok"]
    assert all(not s.collisions for s in report.steps)
    for p, s in zip(preds, report.steps, strict=True):
        if p.step.two_arm:
            assert s.strategy == str(p.decision.strategy), (s.index, s.strategy, p.decision.strategy)
    crossed = next(p for p in preds if "grab left cube_r" in p.step.describe())
    assert str(crossed.decision.strategy) == "joint"
    assert crossed.holds == {"left": crossed.step.op("left").object, "right": crossed.step.op("right").object}


# -- validation on our own broken and awkward scripts --------------------------------------------
HANDOFF = ROOT / "tasks/scenes/handoff.yaml"


def _validate(tmp_path: Path, body: str, capsys, scene: Path = HANDOFF, start: str = "start crossing_5_5\n") -> tuple[int, dict]:
    import json

    from executor.cli import main

    path = tmp_path / "t.task"
    path.write_text(f'scene "{scene}"\n{start}{body}')
    rc = main(["validate", str(path), "--json"])
    return rc, json.loads(capsys.readouterr().out)


def _errors(out: dict) -> list[str]:
    return [e["message"] + " | " + e.get("hint", "") for e in out["errors"]]


def test_retreat_near_the_robot_backs_off_another_way(tmp_path, capsys):
    """20.2: sideways is out of reach here; another direction is not."""
    rc, out = _validate(tmp_path, "grab left cube_l1\nplace left cube_l1 at (0.40, 0.05, 0.766)\nretreat left\n", capsys)
    assert rc == 0, _errors(out)


def test_retreat_that_fails_says_what_was_tried():
    """20.2: a retreat none of whose poses has an IK solution lists every pose tried."""
    from dsl.ast import Span
    from dsl.graph import Op, OpKind
    from executor.causes import explain
    from executor.goals import retreat_goal
    from executor.regions import regions_for
    from executor.world import World
    from robots.collision import CollisionChecker
    from robots.ik import IKSolver
    from robots.kinematics import Kinematics

    task = load_task(ROOT / "tasks/swap_cross.task")
    spec, scene = task.spec, task.scene
    world = World(spec, scene, spec.configuration("crossing_5_5"))
    kin = Kinematics(spec)
    goal = retreat_goal("left", spec, scene, world.state, world.q, kin, regions_for(spec, scene))
    assert len(goal.poses) == len(goal.preference) == 13 and goal.preference[0].startswith("sideways")
    op = Op(0, OpKind.RETREAT, "left", Span("t.task", 3, 1, 3, 13))
    chk = CollisionChecker(spec, scene, world.state, wall=False)
    f = explain(op, goal, world.q, chk, {s: IKSolver(spec, s) for s in spec.arms}, False, {}, "crossing_5_5")
    assert f.message == "retreat left: out of reach: no IK solution"
    (tried,) = f.notes
    assert tried.startswith("tried: sideways") and "3 cm straight up" in tried and "away from the body" in tried


def test_start_in_contact_warns_at_the_start_line(tmp_path, capsys):
    """20.3: crossing_5_5 rests the fingers on the cubes: a warning at line 2, and the first motion may leave."""
    rc, out = _validate(tmp_path, "grab right cube_r2\n", capsys)
    assert rc == 0, _errors(out)
    start = [w for w in out["warnings"] if w["line"] == 2]
    assert start and "in contact" in start[0]["message"] and "cube_l1" in start[0]["message"], out["warnings"]


def test_home_into_a_contact_names_the_configuration_and_the_pair(tmp_path, capsys):
    """20.6: a configuration goal that collides says "configuration X collides: A <-> B", not IK words."""
    rc, out = _validate(tmp_path, "grab left cube_l1\nopen left\nhome left\n", capsys)
    assert rc == 1
    (msg,) = [e for e in _errors(out) if e.startswith("home left")]
    assert "start configuration 'crossing_5_5' collides" in msg and "<-> object:cube_l1" in msg and "IK" not in msg, msg


def test_open_while_holding_releases_where_it_rests(tmp_path, capsys):
    """20.4: `open` of a hand that holds a cube resting on a support lets go of it there."""
    rc, out = _validate(tmp_path, "grab left cube_l1\nopen left\nretreat left\ngrab left cube_l1\n", capsys)
    assert rc == 0, _errors(out)
    assert out["steps"][1]["holds"] == {}


def test_open_while_holding_in_the_air_would_drop(tmp_path, capsys):
    """20.4: ... and is an error where the object would not rest on anything."""
    rc, out = _validate(tmp_path, "grab left cube_l1\nmove left to (0.40, 0.60, 0.95)\nopen left\n", capsys)
    assert rc == 1
    assert any(e.startswith("open left would drop cube_l1") and "not rest on a support" in e for e in _errors(out)), _errors(out)


def test_open_while_holding_fails_the_run_without_corrupting_the_world(tmp_path):
    """20.4 in the run (a world validation did not see: no predictions): the step fails, the cube stays in the hand."""
    path = tmp_path / "t.task"
    path.write_text(f'scene "{HANDOFF}"\nstart crossing_5_5\ngrab left cube_l1\nmove left to (0.40, 0.60, 0.95)\nopen left\n')
    task = load_task(path)
    runner = Runner(task, RunSettings(seed=1), predictions=[])
    report = runner.run()
    assert not report.success
    assert report.steps[-1].status == "failed" and "would drop cube_l1" in report.steps[-1].message
    assert runner.world.state.held_by("left") == "cube_l1"


def test_place_both_checks_its_target_for_overlap(tmp_path, capsys):
    """20.5: as `place` does, before planning the carry."""
    scene = ROOT / "tests/scenes/tray_blocked.yaml"
    rc, out = _validate(tmp_path, "grab_both tray_1\nplace_both tray_1 at tray_spot\n", capsys, scene=scene)
    assert rc == 1
    assert any("tray_1 would overlap cube_1 at its target" in e for e in _errors(out)), _errors(out)


def test_the_arm_in_the_way_is_named_and_no_other_arm_is_offered(tmp_path, capsys):
    """20.6: the left hand stands over cube_l1 (it placed it there): say so; do not say "try the left arm"."""
    body = "move_both:\n    left: grab cube_l1\n    right: grab cube_r1\nmove_both:\n    left: place cube_l1 at spot_l1\n" \
           "    right: place cube_r1 at spot_r1\ngrab right cube_l1\n"  # fmt: skip
    rc, out = _validate(tmp_path, body, capsys)
    assert rc == 1
    (msg,) = [e for e in _errors(out) if e.startswith("grab right cube_l1")]
    assert "<->" in msg and "the left arm is in the way" in msg and "line 7" in msg and "try the" not in msg, msg


def test_after_a_failed_grab_its_object_blocks_nothing(tmp_path, capsys):
    """20.7: one error, not a second about an object that validation left at its start."""
    body = "grab left cube_r2\nplace left cube_r2 at spot_l1\ngrab right cube_r1\nplace right cube_r1 at (0.44, -0.72, 0.766)\n"
    rc, out = _validate(tmp_path, body, capsys)
    assert rc == 1
    assert len(out["errors"]) == 1 and out["errors"][0]["message"].startswith("grab left cube_r2"), _errors(out)


def test_handover_point_inside_the_table_says_so(tmp_path, capsys):
    """20.8: not "out of reach"."""
    rc, out = _validate(tmp_path, "grab left cube_l2\nhandover cube_l2 from left to right at (0.6, 0.0, 0.70)\n", capsys)
    assert rc == 1
    (msg,) = _errors(out)
    assert "lies inside table" in msg and "reach" not in msg, msg


def test_handover_searched_everywhere_does_not_ask_for_a_point(tmp_path, capsys):
    """20.8: where bimanual searched the meeting points itself, the hint does not ask for one."""
    scene = ROOT / "tasks/scenes/handoff.yaml"
    rc, out = _validate(tmp_path, "grab right cube_r1\nhandover cube_r1 from right to left\n", capsys, scene=scene)
    if rc == 0:
        return  # found: nothing to say
    (msg,) = _errors(out)
    assert "`at" not in msg.split("|", 1)[1], msg


def test_place_both_of_a_one_handed_object_hints_the_one_hand(tmp_path, capsys):
    """20.8: the grab_both hint only for two-handed objects."""
    rc, out = _validate(tmp_path, "grab left cube_l1\nplace_both cube_l1 at spot_l1\n", capsys)
    assert rc == 1
    (msg,) = _errors(out)
    assert "grab_both" not in msg and "place left cube_l1" in msg, msg


def test_robot_line_contradicting_the_scene(tmp_path, capsys):
    """20.9: an error at the robot line naming both robots; --json still a valid object."""
    rc, out = _validate(tmp_path, "grab left cube_l1\n", capsys, start="robot panda_dual\nstart ready\n")
    assert rc == 1 and out["valid"] is False
    (err,) = out["errors"]
    assert err["line"] == 2 and "panda_dual" in err["message"] and "justin" in err["message"], err

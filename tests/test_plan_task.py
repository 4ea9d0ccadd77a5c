"""plan-task (issue 23): a goal becomes a validated script that runs; goal errors are one message."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
LOGO_GOAL = ROOT / "examples" / "dlr_logo_goal.yaml"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "executor.cli", *args], capture_output=True, text=True, cwd=ROOT, timeout=400)


@pytest.fixture(scope="module")
def logo(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "logo.task"
    r = cli("plan-task", str(LOGO_GOAL), "-o", str(out), "--explain")
    assert r.returncode == 0, r.stderr
    return out, r


def test_the_dlr_logo_goal_becomes_a_script_that_validates_and_runs(logo, tmp_path):
    out, r = logo
    assert "lower bound" in r.stdout and "validated" in r.stdout
    text = out.read_text()
    assert text.startswith("# Written by `bimanual plan-task") and text.count("move_both:") >= 20
    assert "baseline" not in text.splitlines()[0]  # its model sum is the longer: not validated (no time spent on it)
    v = cli("validate", str(out), "--json")
    assert v.returncode == 0, v.stderr
    report = tmp_path / "r.json"
    run = cli("run", str(out), "--report", str(report))
    assert run.returncode == 0, run.stderr[-2000:]
    rep = json.loads(report.read_text())
    assert rep["success"] and rep["totals"]["collisions"] == 0
    parallel = rep["totals"]["by_strategy"]["parallel"]["steps"]
    assert parallel >= 2 * len(rep["steps"]) / 3  # most steps parallel (tasks/dlr_logo.task, by hand: 18 of 23)
    predicted = float(text.splitlines()[0].split("predicted motion ")[1].split(" s")[0])
    executed = rep["totals"]["execution_s"]
    assert abs(executed - predicted) / executed <= 0.15, (predicted, executed)


def test_the_same_goal_and_seed_give_the_same_script(logo, tmp_path):
    out, _ = logo
    again = tmp_path / "again.task"
    r = cli("plan-task", str(LOGO_GOAL), "-o", str(again))
    assert r.returncode == 0, r.stderr
    strip = lambda t: [line for line in t.splitlines() if not line.startswith("# Written")]  # noqa: E731  (the goal's path is in it)
    assert strip(again.read_text()) == strip(out.read_text())


BAD_GOALS = [
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nfill:\n  - {slots: 'D*', objects: 'cube_*'}\nfil: []\n", "goal.yaml:4:1: unknown key 'fil'"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_99: D1\n", "goal.yaml:3:3: unknown object 'cube_99'"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  table: D1\n", "goal.yaml:3:3: table is a support (objects stand on it), not an object a hand moves"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: D99\n", "goal.yaml:3:11: unknown slot 'D99'"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nfill:\n  - {slots: '*', objects: 'cube_1*'}\n", "22 slots to fill but only"),
    ("scene: ../../tasks/scenes/nope.yaml\nfill: []\n", "goal.yaml:1:8: no scene"),
    # where a target is wrong, the target is blamed (it was "no arm can both grasp it ... and put it at any of its targets")
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: {at: [3.0, 0.0, 0.766]}\n",
     "goal.yaml:3:11: cube_1's target (3, 0, 0.766, 0): (3.00, 0.00) is on no support"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: {at: [0.6, 0.3, 1.2]}\n", "cube_1 would float 0.43 m above table"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: {at: [0.6, 0.0, 0.766]}\n  cube_2: {at: [0.62, 0.0, 0.766]}\n",
     "goal.yaml:4:11: the targets of cube_1 and cube_2 are too close: cube_2 would overlap cube_1 there"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: {at: [0.86, 0.15, 0.766]}\nfill:\n  - {slots: [L1], objects: 'cube_2*'}\n",
     "goal.yaml:3:11: cube_1's target (0.86, 0.15, 0.766, 0) overlaps slot L1 (to be filled, by cube_2 say)"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nstart: cubes_52\nplace:\n  cube_1: D1\n",
     "goal.yaml:2:8: no configuration 'cubes_52'; did you mean 'cubes_5_2'?; start names one of the robot's: crossing_5_5, cubes_5_2"),
    # a target on a table that no arm reaches with the cube in its hand: the grasp is not blamed
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: {at: [0.0, 0.95, 0.766]}\n",
     "cube_1: the left arm grasps it where it stands, but cannot put it at (0, 0.95, 0.766, 0)"),
    ("scene: ../../tasks/scenes/dlr_logo.yaml\nplace:\n  cube_1: D1\n  cube_2: D1\n", "slot D1 is filled twice"),
    # a tray is carried with both hands: said before any planning (the written script did not parse)
    ("scene: ../../tasks/scenes/tray.yaml\nplace:\n  tray_1: tray_spot\n", "goal.yaml:3:3: tray_1 (a tray) is carried with both hands, which plan-task does not plan"),
    # the tray stands on one of the two slots: one slot is left over, not "taken by tray_1" (it was)
    ("scene: ../../tasks/scenes/tray.yaml\nfill:\n  - {slots: '*', objects: '*'}\n", "1 slot to fill but only 0 objects may fill them (tray_1 stands on tray_home already)"),
]


@pytest.mark.parametrize(("body", "expected"), BAD_GOALS)
def test_a_goal_that_cannot_be_planned_is_one_message(tmp_path, body, expected):
    folder = tmp_path / "a" / "b"
    folder.mkdir(parents=True)
    goal = folder / "goal.yaml"
    goal.write_text(body.replace("../../tasks", str(ROOT / "tasks")) if "nope" not in body else body)
    r = cli("plan-task", str(goal), "-o", str(tmp_path / "out.task"))
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert expected in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out.task").exists()


def test_bench_plan_task_runs_random_goals_against_the_baseline(tmp_path):
    js = tmp_path / "b.json"
    r = cli("bench", "plan-task", "--goals", "1", "--max-cubes", "10", "--json", str(js))
    assert r.returncode == 0, r.stderr
    assert "CP-SAT vs baseline" in r.stdout and "validated and ran to success" in r.stdout
    figures = json.loads(js.read_text())
    assert figures["goals"] == 1 and figures["success"] == 1
    # how each kind of step ran against its prediction: the figures a profile's step_over_model is set from
    assert "executed / predicted motion per kind of step" in r.stdout
    ratios = {k: v for k, v in figures.items() if k.startswith("executed_over_predicted_")}
    assert "executed_over_predicted_parallel_grab" in ratios and all(0.3 < v < 3.0 for v in ratios.values()), ratios


def test_a_dual_panda_goal_becomes_a_script_that_runs(tmp_path):
    out, report = tmp_path / "panda.task", tmp_path / "r.json"
    r = cli("plan-task", str(ROOT / "examples" / "panda_logo_goal.yaml"), "-o", str(out))
    assert r.returncode == 0, r.stderr
    run = cli("run", str(out), "--report", str(report))
    assert run.returncode == 0, run.stderr[-2000:]
    rep = json.loads(report.read_text())
    assert rep["success"] and rep["totals"]["collisions"] == 0


def test_the_baseline_is_written_where_the_model_says_it_moves_less(tmp_path):
    """A goal whose CP-SAT plan, once validation banned the jobs it refused, moves no less in the
    model than the nearest-pairs-first baseline: the baseline is validated too (its model sum
    within BASELINE_TIE of the plan's), and the one the validated prediction says moves less is
    written (there: the baseline, 8.6 s against 12.0 s; executed 8.2 s against 11.6 s). The DLR
    logo's baseline is not validated (its model sum 1.19x the plan's): the test above."""
    from executor.taskplan.script import plan_task

    r = plan_task(ROOT / "tests" / "data" / "baseline_wins" / "goal.yaml", tmp_path / "out.task")
    assert r.chosen == "baseline" and set(r.alternatives) >= {"CP-SAT", "baseline"}
    assert r.alternatives["baseline"] < r.alternatives["CP-SAT"] and r.predicted_s == r.alternatives["baseline"]
    assert "(baseline; CP-SAT" in r.text.splitlines()[0]


def test_no_pair_of_the_logo_places_crosses_over(logo):
    """The solver's pairs are uncrossed where both arms reach the targets the other way round
    (solve.uncrossed): a joint place whose left target lies right of the right one detours
    (1.5-2x the model's estimate). An earlier plan put cube_4 at L5 and cube_19 at L1."""
    import re

    from robots.scene import load_scene

    out, _ = logo
    scene = load_scene(ROOT / "tasks" / "scenes" / "dlr_logo.yaml")
    text = out.read_text()
    pairs = re.findall(r"left: place \S+ at (\w+)\n\s+right: place \S+ at (\w+)", text)
    assert len(pairs) >= 10
    crossed = [(a, b) for a, b in pairs if scene.slot(a).pose.position[1] < scene.slot(b).pose.position[1] - 1e-9]
    assert crossed == []


def test_a_solve_stopped_by_its_limit_is_not_read_as_no_assignment(monkeypatch):
    """CP-SAT stopped by its deterministic limit before it had any assignment (UNKNOWN: a large
    goal, or a short limit) goes on with 4x, then 16x the limit; read as "no assignment reaches
    every target", a 30-cube goal was refused. The DLR logo's bound with a limit that starts
    UNKNOWN: found, the same as the default's."""
    from executor.taskplan import solve
    from executor.taskplan.goal import load_goal
    from executor.taskplan.model import build

    model = build(load_goal(LOGO_GOAL))
    default = solve.lower_bound(model, 1, set())
    monkeypatch.setattr(solve, "BOUND_DETERMINISTIC_S", 0.001)  # UNKNOWN at 0.001 and 0.004 on this model (measured)
    slow = solve.lower_bound(model, 1, set())
    assert default is not None and slow is not None
    assert abs(slow[0] - default[0]) < 0.1 and slow[1] in ("FEASIBLE", "OPTIMAL")
    monkeypatch.setattr(solve, "LIMIT_SCALES", (1,))
    assert solve.lower_bound(model, 1, set()) is None  # what it did before: None, i.e. "no assignment"


ACROSS_GOAL = ROOT / "examples" / "across_goal.yaml"


def _runs(script: Path, tmp_path: Path) -> dict:
    report = tmp_path / f"{script.stem}.json"
    run = cli("run", str(script), "--report", str(report))
    assert run.returncode == 0, run.stderr[-2000:]
    rep = json.loads(report.read_text())
    assert rep["success"] and rep["totals"]["collisions"] == 0
    return rep


def test_cubes_that_must_change_sides_go_the_way_the_model_predicts_shortest(tmp_path):
    """cube_3 goes from the left side table to the right half of the table, where no one arm
    reaches both: a hand-over or a put-down; cube_12 near the middle: the right arm carries it
    across alone. Each way, chosen or forced, validates and runs; forced crossing is one message."""
    out = tmp_path / "auto.task"
    r = cli("plan-task", str(ACROSS_GOAL), "-o", str(out), "--explain")
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert "handover cube_3 from left to right\nplace right cube_3 at" in text
    assert "it must change sides -- the left arm hands it over (handover" in text and "against put-down" in text
    assert "grab right cube_12\nplace right cube_12 at" in text  # crossing: shorter than either relay here
    assert "handover from the left hand to the right" in r.stdout
    _runs(out, tmp_path)

    down = tmp_path / "down.task"
    r = cli("plan-task", str(ACROSS_GOAL), "-o", str(down), "--relay", "put-down")
    assert r.returncode == 0, r.stderr
    text = down.read_text()
    assert "place left cube_3 at (" in text and "    left: home\n    right: grab cube_3\nplace right cube_3 at" in text
    assert "grab right cube_12\nplace right cube_12 at (" in text and "    left: grab cube_12" in text  # cube_12 too: only that way
    assert "--relay put-down: no other way weighed" in text
    _runs(down, tmp_path)

    r = cli("plan-task", str(ACROSS_GOAL), "-o", str(tmp_path / "cross.task"), "--relay", "crossing")
    assert r.returncode == 1 and "cube_3: the left arm grasps it where it stands, but cannot put it at" in r.stderr and "Traceback" not in r.stderr


def test_bench_relays_runs_every_way_and_the_choice_is_the_quickest(tmp_path):
    js = tmp_path / "b.json"
    # one seeded goal (seed 4's: no arm crosses alone and no hand-over meets, the put-down is
    # chosen and run): 7 s, where seed 1's goal -- every way feasible, two hand-over searches --
    # took 20 s of the suite; a choice among ways: test_cubes_that_must_change_sides_go_the_way...
    r = cli("bench", "relays", "--goals", "1", "--seed", "4", "--scene", "tasks/scenes/panda/logo.yaml", "--json", str(js))
    assert r.returncode == 0, r.stderr
    assert "model's choice" in r.stdout and r.stdout.count("infeasible") == 2 and "put-down" in r.stdout
    figures = json.loads(js.read_text())
    assert figures["goals"] == 1 and figures["confirmed"] == 1


def test_a_fill_that_needs_more_cubes_than_one_side_holds_hands_one_over(tmp_path):
    """Two of the three slots lie on the right, but only one of the three cubes does: one of the
    left arm's cubes must cross, and the model hands it over (shorter than a put-down here)."""
    goal = tmp_path / "fill.yaml"
    goal.write_text(f"scene: {ROOT / 'tasks/scenes/dlr_logo.yaml'}\nfill:\n"
                    "  - {slots: [R1, R3, D1], objects: [cube_3, cube_9, cube_13]}\n")  # fmt: skip
    out = tmp_path / "fill.task"
    r = cli("plan-task", str(goal), "-o", str(out))
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert text.count("\nhandover ") == 1 and "from left to right" in text
    _runs(out, tmp_path)


def _goal(tmp_path, body: str) -> Path:
    goal = tmp_path / "goal.yaml"
    goal.write_text(f"scene: {ROOT / 'tasks/scenes/dlr_logo.yaml'}\n{body}")
    return goal


CUBE_1_START, CUBE_3_START = "[0.156, 0.675, 0.766]", "[0.292, 0.617, 0.766]"  # tasks/scenes/dlr_logo.yaml


def test_a_target_where_another_cube_stands_waits_for_it_to_leave(tmp_path):
    """cube_1 goes where cube_3 stands at the start, cube_3 to D1: cube_3 leaves first, never in
    the same step as cube_1 arrives; the script runs."""
    goal = _goal(tmp_path, f"place:\n  cube_1: {{at: {CUBE_3_START}}}\n  cube_3: D1\n")
    out = tmp_path / "o.task"
    r = cli("plan-task", str(goal), "-o", str(out))
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert "(after cube_3 has left (0.292, 0.617, 0.766, 0): it stood there at the start)" in text
    code = [line for line in text.splitlines() if not line.startswith("#")]
    assert max(k for k, line in enumerate(code) if "cube_3" in line) < min(k for k, line in enumerate(code) if "cube_1" in line)
    _runs(out, tmp_path)


def test_an_object_beside_its_target_is_moved_there_not_taken_for_in_place(tmp_path):
    """"In place" is within 2 cm of the target; a cube 4 cm beside it is moved (its footprint
    overlaps the target, but it leaves as it is taken). The tray, 0.35 m from its slot, was
    "in place already" (its footprint reaches that far) and the goal "nothing to do"."""
    x, y, z = (float(v) for v in CUBE_1_START.strip("[]").split(","))
    goal = _goal(tmp_path, f"place:\n  cube_1: {{at: [{x + 0.04}, {y}, {z}]}}\n")
    out = tmp_path / "o.task"
    r = cli("plan-task", str(goal), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "grab left cube_1" in out.read_text() or "grab right cube_1" in out.read_text()


def test_a_cube_that_stands_on_its_target_already_stays(tmp_path):
    goal = _goal(tmp_path, f"place:\n  cube_1: {{at: {CUBE_1_START}}}\n  cube_3: D1\n")
    out = tmp_path / "o.task"
    r = cli("plan-task", str(goal), "-o", str(out))
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert "# already in place at the start: cube_1 at (0.156, 0.675, 0.766, 0)" in text and "grab left cube_1" not in text
    assert "cube_1" not in "\n".join(line for line in text.splitlines() if not line.startswith("#"))


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        (f"place:\n  cube_1: {{at: {CUBE_3_START}}}\n", "goal.yaml:3:11: (0.292, 0.617, 0.766, 0) is taken by cube_3, which stands there"),
        (f"place:\n  cube_1: {{at: {CUBE_3_START}}}\n  cube_3: {{at: {CUBE_1_START}}}\n", "goal.yaml:3:3: cube_1 and cube_3 stand on each other's targets"),
        (f"place:\n  cube_1: {{at: {CUBE_1_START}}}\n", "nothing to do: every target holds one of its objects at the start already"),
    ],
)
def test_targets_taken_at_the_start_that_cannot_be_planned_are_one_message(tmp_path, body, expected):
    r = cli("plan-task", str(_goal(tmp_path, body)), "-o", str(tmp_path / "o.task"))
    assert r.returncode == 1 and expected in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_steps_that_wait_for_each_other_are_found_and_ordered():
    from executor.taskplan.goal import Target
    from executor.taskplan.model import Job
    from executor.taskplan.solve import Step, find_cycle, topological
    from robots.world import Pose

    def job(obj, arm, target, occupant=None):
        return Job(obj, arm, Target(Pose(), target, target, occupant), None, None, 0.0, 0.0, 0.0, 0.0)

    a = Step(job("a", "left", "T1", occupant="b"), None)  # a goes where b stands
    b = Step(None, job("b", "right", "T2", occupant="c"))  # b goes where c stands
    c = Step(job("c", "left", "T3"), None)
    assert find_cycle([a, b, c]) is None
    assert [s for s in topological([a, b, c])] == [c, b, a]
    ring = Step(None, job("c", "right", "T3", occupant="a"))  # ... and c where a stands
    assert sorted(find_cycle([a, b, ring])) == [0, 1, 2]
    assert find_cycle([Step(job("a", "left", "T1", occupant="b"), job("b", "right", "T2"))]) == [0]  # one pair


def test_when_validation_refused_the_last_ways_the_message_says_so_not_no_arm(tmp_path, monkeypatch):
    """A goal whose every way validation refuses in turn: the solver then has no assignment left,
    and the message names validation's refusal as the cause -- it used to say "no arm can put
    cube_1 at D1", which a user reads as out of reach (bench plan-task's baseline said so of
    goals whose CP-SAT script ran). Validation here refuses every draft's first step (the real
    model, solver and bans)."""
    import executor.predict as P
    from dsl.ast import Span
    from dsl.errors import Diagnostic
    from executor.taskplan.goal import GoalError
    from executor.taskplan.script import plan_task

    real = P.predict

    def refusing(graph, spec, scene, **kw):
        predictions, diags = real(graph, spec, scene, **kw)
        line = graph.steps[0].span.line
        return predictions, [*diags, Diagnostic(Span("o.task", line, 1, line, 2), "the hand would hit the shelf")]

    monkeypatch.setattr(P, "predict", refusing)
    with pytest.raises(GoalError) as exc:
        plan_task(_goal(tmp_path, "place:\n  cube_1: D1\n"), tmp_path / "o.task")
    msg = str(exc.value)
    assert "validation refused every assignment left (an earlier draft's line" in msg and "the hand would hit the shelf" in msg, msg
    assert "no assignment reaches every target" not in msg


def test_a_ring_through_a_pair_runs_that_pair_as_two_steps():
    """A pair whose left job goes where c stands, while c goes where the pair's right object
    stands: the pair and c's step wait for each other. Split, the pair's jobs are two steps and
    the ring is gone (c after the right job, the left job after c); a ring of single jobs is left
    to the solver. The DLR logo goal's own model and jobs, the targets' occupants set by hand."""
    import dataclasses

    from executor.taskplan.goal import load_goal
    from executor.taskplan.model import build
    from executor.taskplan.solve import Step, _split_rings, find_cycle, topological

    model = build(load_goal(LOGO_GOAL))
    left = next(j for j in model.jobs if j.arm == "left")
    right = next(j for j in model.jobs if j.arm == "right" and j.obj != left.obj and j.target.label != left.target.label)
    c = next(j for j in model.jobs if j.obj not in (left.obj, right.obj) and j.target.label not in (left.target.label, right.target.label))
    a = dataclasses.replace(left, target=dataclasses.replace(left.target, occupant=c.obj))  # a goes where c stands
    c = dataclasses.replace(c, target=dataclasses.replace(c.target, occupant=right.obj))  # c goes where b stands
    steps = [Step(a, right), Step(c, None) if c.arm == "left" else Step(None, c)]
    why = [["y", "xa", "xb"], ["xc"]]
    assert find_cycle(steps) is not None
    assert _split_rings(model, steps, why) is None
    assert len(steps) == 3 and all(len(st.jobs) == 1 for st in steps) and why == [["xa"], ["xb"], ["xc"]]
    assert [st.jobs[0].obj for st in topological(steps)] == [right.obj, c.obj, a.obj]
    ring = [Step(dataclasses.replace(a, target=dataclasses.replace(a.target, occupant=c.obj)), None),
            Step(None, dataclasses.replace(c, arm="right", target=dataclasses.replace(c.target, occupant=a.obj)))]  # fmt: skip
    assert sorted(_split_rings(model, ring, [["xa"], ["xc"]])) == [0, 1]  # single jobs: the solver's to cut


def test_a_goal_the_robot_cannot_reach_is_told_from_a_mistake_in_the_file(tmp_path):
    """bench plan-task draws a random goal again when the robot cannot reach it (Unreachable)
    and stops on a mistake in the goal (any other GoalError); it told them apart by words of
    the message, which a clearer message had changed."""
    from executor.taskplan.goal import GoalError, Unreachable
    from executor.taskplan.script import plan_task

    scene = ROOT / "tasks" / "scenes" / "dlr_logo.yaml"
    far = tmp_path / "far.yaml"  # on a side table's far corner: the left arm grasps the cube but cannot put it there
    far.write_text(f"scene: {scene}\nplace:\n  cube_1: {{at: [0.0, 0.95, 0.766]}}\n")
    with pytest.raises(Unreachable, match="the left arm grasps it where it stands, but cannot put it at"):
        plan_task(far, tmp_path / "far.task")
    floating = tmp_path / "floating.yaml"
    floating.write_text(f"scene: {scene}\nplace:\n  cube_1: {{at: [0.6, 0.3, 1.2]}}\n")
    with pytest.raises(GoalError, match="would float") as got:
        plan_task(floating, tmp_path / "floating.task")
    assert not isinstance(got.value, Unreachable)

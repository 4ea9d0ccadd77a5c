"""Validation predicts what runs (issue 10.6-10.8): for every task script in the repository, the
strategy validate predicts for each step is the one the run executes, nothing is escalated, and
a strategy the script forces is kept -- or validation says why it cannot be."""

from __future__ import annotations

from pathlib import Path

import pytest

from executor.cli import main
from executor.load import load_task
from executor.predict import predict
from executor.runner import Runner
from executor.settings import RunSettings

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = sorted((ROOT / "tasks").rglob("*.task")) + sorted((ROOT / "examples").glob("*.task"))  # both robots


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_predicted_strategy_is_executed(path):
    task = load_task(path)
    predictions, diags = predict(task.graph, task.spec, task.scene)
    assert [d for d in diags if d.severity == "error"] == []
    # the one warning a task may have: its start rests fingers on objects (the thesis' crossing_5_5, issue 20.3)
    assert all("start configuration" in d.message for d in diags), [d.message for d in diags]
    report = Runner(task, RunSettings(seed=1), predictions=predictions).run()
    assert report.success, [(s.index, s.message) for s in report.steps if s.status != "ok"]
    assert [str(p.decision.strategy) for p in predictions] == [s.strategy for s in report.steps]
    assert not any(s.escalated_from for s in report.steps)
    # the run went where validation said: the validated goal configurations were reached
    assert not any("could not be reached" in s.message for s in report.steps)


def test_forced_parallel_onto_the_wall_is_a_validation_error(tmp_path, capsys):
    scene = (ROOT / "tasks" / "scenes" / "dlr_logo.yaml").as_posix()
    task = tmp_path / "wall.task"
    task.write_text(
        f'scene "{scene}"\nstart cubes_5_2\n\n'
        "move_both:\n    left: grab cube_5\n    right: grab cube_19\n"
        "move_both using parallel:\n    left: place cube_5 at L5\n    right: place cube_19 at R1\n"
    )
    assert main(["validate", str(task)]) == 1
    err = capsys.readouterr().err
    assert "parallel (`using parallel` in the script): an arm touches the virtual wall" in err, err
    assert "hint: use joint or sequential" in err


def test_forced_joint_without_a_free_goal_pair_is_a_warning(capsys):
    """The offline check tries 6 x 6 goal pairs; the 14-DOF planner searches more, so validate warns and run tries."""
    assert main(["validate", str(ROOT / "tasks" / "crossing.task"), "--strategy", "joint"]) == 0
    err = capsys.readouterr().err
    assert "warning: joint (forced by --strategy): no pair of the arms' first 6 goal configurations" in err, err
    task = load_task(ROOT / "tasks" / "crossing.task")
    report = Runner(task, RunSettings(seed=1, strategy="joint")).run()
    assert report.success and all(s.strategy == "joint" for s in report.steps)  # and the run finds one


def test_kinematic_errors_once_per_place(capsys):
    """A loop that repeats a failing step reports it once, with a note of the other iterations."""
    assert main(["validate", str(ROOT / "tasks" / "dlr_logo.task"), "--strategy", "parallel"]) == 1
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if ": error: " in line]
    assert len(errors) == len(set(errors)) >= 2, err
    assert "note: the same in 1 more iteration of this loop" in err


def test_retreat_of_an_arm_already_out_of_the_band_runs_as_validated(tmp_path, capsys):
    scene = (ROOT / "tasks" / "scenes" / "cubes_22.yaml").as_posix()
    task = tmp_path / "retreat.task"
    task.write_text(f'scene "{scene}"\nstart cubes_5_2\n\nretreat left\ngrab left cube_9\nretreat left\nretreat right\n')
    assert main(["validate", str(task)]) == 0
    assert main(["run", str(task), "--report", str(tmp_path / "r.json")]) == 0
    out = capsys.readouterr().out
    assert "SUCCESS" in out and "thesis" not in out.splitlines()[-2]  # no thesis figure beside a task the thesis did not run


def test_an_escalation_always_says_why(monkeypatch):
    """Issue 10.7: a chosen strategy that cannot be planned gives way to sequential, and says why."""
    from executor.errors import StepFailed
    from executor.strategies import joint

    task = load_task(ROOT / "tasks" / "crossing.task")
    runner = Runner(task, RunSettings(seed=1))

    def no_joint(ctx, step, goals, rep):
        raise StepFailed("14-DOF: timeout (injected)")

    monkeypatch.setattr(joint, "plan", no_joint)
    report = runner.run()
    joint = [s for s in report.steps if s.escalated_from == "joint"]
    assert joint and all(s.strategy == "sequential" and s.status == "ok" for s in joint)
    assert all("14-DOF planning failed (14-DOF: timeout (injected)): planned sequentially instead" in s.message for s in joint)


def test_a_forced_strategy_is_never_replaced(monkeypatch):
    from executor.errors import StepFailed
    from executor.strategies import joint

    task = load_task(ROOT / "tasks" / "crossing.task")
    runner = Runner(task, RunSettings(seed=1, strategy="joint"))

    def no_joint(ctx, step, goals, rep):
        raise StepFailed("14-DOF: timeout (injected)")

    monkeypatch.setattr(joint, "plan", no_joint)
    report = runner.run()
    assert not report.success and report.steps[0].status == "failed" and report.steps[0].strategy == "joint"
    assert "joint (forced) could not be planned: 14-DOF: timeout (injected)" in report.steps[0].message

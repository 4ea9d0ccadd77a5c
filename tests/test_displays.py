"""Displays (issue 10.13): columns never cut a name into another, poses show their yaw, steps of an
included script name that script, a slice past the end warns, fmt keeps blank lines between groups."""

from __future__ import annotations

import json
from pathlib import Path

from executor.cli import main
from executor.report import RunReport, StepReport
from executor.report_text import clip, step_table

ROOT = Path(__file__).resolve().parent.parent
SCENE = (ROOT / "tasks" / "scenes" / "cubes_22.yaml").as_posix()


def _script(tmp_path) -> Path:
    (tmp_path / "part.task").write_text("move_both:\n    left: grab cube_9\n    right: grab cube_13\n")
    main_task = tmp_path / "main.task"
    main_task.write_text(
        f'scene "{SCENE}"\nstart cubes_5_2\n\nlet cs = [cube_1, cube_2]\nfor c in cs[0:5]:\n    open left\n\n'
        'include "part.task"\nmove_both:\n    left: place cube_9 at l1\n    right: place cube_13 at r1\n'
        "move right to (0.7, -0.4, 1.0, 30)\n"
    )
    return main_task


def test_validate_text_and_json(tmp_path, capsys):
    task = _script(tmp_path)
    assert main(["validate", str(task)]) == 0
    cap = capsys.readouterr()
    assert "part.task:1" in cap.out  # the included step names its script
    assert "move right to (0.700, -0.400, 1.000 m, 30 deg)" in cap.out  # the yaw is shown
    assert "warning: cs[0:5] goes past the end of 'cs' (2 items): 2 are used" in cap.err
    assert main(["validate", str(task), "--json"]) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    assert [Path(s["file"]).name for s in steps] == ["main.task", "main.task", "part.task", "main.task", "main.task"]


def test_long_operations_are_never_cut_into_another_name():
    op = "place left cube_13 at l13 | place right cube_12 at r12"
    assert clip(op, 40).endswith("…") and len(clip(op, 40)) == 40
    assert clip("grab left cube_13", 40) == "grab left cube_13"
    rep = RunReport("main.task", 1, "auto", "RRTConnect")
    rep.steps.append(StepReport(0, 3, op, ["left", "right"], "joint", "r", status="ok", file="other.task"))
    table = step_table(rep)
    assert "other.task:3" in table and "…" in table and "cube_1 " not in table


def test_fmt_keeps_blank_lines_between_groups(tmp_path, capsys):
    src = f'scene "{SCENE}"\nstart cubes_5_2\n\n# first the left hand\nopen left\nclose left\n\n\nopen right\nclose right\n'
    task = tmp_path / "groups.task"
    task.write_text(src)
    assert main(["fmt", str(task)]) == 0
    out = capsys.readouterr().out
    assert out == src.replace("\n\n\n", "\n\n")  # kept, several blank lines become one
    task.write_text(out)
    assert main(["fmt", "--check", str(task)]) == 0

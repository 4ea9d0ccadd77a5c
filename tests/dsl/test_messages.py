"""Messages that point the right way (issue 10.10-10.12): hints for typos, names of the wrong
kind, consequences of an error as notes of it, one error per mistake."""

from __future__ import annotations

from pathlib import Path

import pytest

from executor.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCENE = (ROOT / "tasks" / "scenes" / "cubes_22.yaml").as_posix()


def _validate(tmp_path, capsys, body: str) -> tuple[int, list[str], str]:
    task = tmp_path / "t.task"
    task.write_text(f'scene "{SCENE}"\nstart cubes_5_2\n\n{body}')
    code = main(["validate", str(task)])
    err = capsys.readouterr().err
    return code, [line for line in err.splitlines() if ": error: " in line], err


@pytest.mark.parametrize(
    "body, hint",
    [
        ("grap left cube_1\n", "did you mean `grab`?"),
        ("grab lfet cube_1\n", "did you mean `left`?"),
        ("grab lfet\n", "did you mean `left`?"),
        ("move_both using paralel:\n    left: grab cube_1\n    right: grab cube_12\n", "did you mean `parallel`?"),
        ("move left to cube_9\n", "the configurations are: "),
    ],
)
def test_hints(tmp_path, capsys, body, hint):
    code, errors, err = _validate(tmp_path, capsys, body)
    assert code == 1 and len(errors) == 1, err
    assert f"hint: {hint}" in err, err


@pytest.mark.parametrize(
    "body, first, note",
    [
        ("grab left cube_99\nplace left cube_99 at l1\n", "unknown object 'cube_99'", "line 5: unknown object 'cube_99'"),
        (
            "grab left cube_1\ngrab left cube_2\nplace left cube_2 at l1\nplace left cube_1 at l2\n",
            "the left hand already holds cube_1",
            "line 7: the left hand does not hold cube_1",
        ),
        ("grab left cube_1\nplace left cube_1 at nowhere\ngrab left cube_2\nplace left cube_2 at l1\n", "unknown slot 'nowhere'", None),
        (
            "grab right cube_1\ngrab left cube_1\nplace left cube_1 at l1\n",
            "cube_1 is held by the right hand",
            "line 6: the left hand does not hold",
        ),
    ],
    ids=["unknown-object", "full-hand", "bad-slot", "other-hand"],
)
def test_consequences_are_notes_of_the_first_error(tmp_path, capsys, body, first, note):
    code, errors, err = _validate(tmp_path, capsys, body)
    assert code == 1 and len(errors) == 1 and first in errors[0], err
    if note:
        assert f"note: {note}" in err, err
    assert "try the" not in err  # no hint built on a world that the failed step left wrong


def test_kinematic_consequences(tmp_path, capsys):
    # the first place is off its support: validation goes on as if it had put the cube down
    code, errors, err = _validate(
        tmp_path,
        capsys,
        "grab left cube_9\nplace left cube_9 on side_table_left at (0.55, 0.2)\ngrab left cube_6\nplace left cube_6 at l1\n",
    )
    assert code == 1 and len(errors) == 1 and "(0.55, 0.20) is off side_table_left's top" in errors[0], err

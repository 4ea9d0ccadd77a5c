"""Input limits (issue 10.16): each is one clear error, never a hang or running out of memory."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from dsl.errors import DSLError
from dsl.parser import parse
from executor.cli import main
from robots.errors import InputFileError
from robots.scene import MAX_BODIES, load_scene

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def workdir(tmp_path):
    shutil.copytree(ROOT / "tasks" / "scenes", tmp_path / "scenes")
    return tmp_path


def _errors(capsys) -> list[str]:
    return [line for line in capsys.readouterr().err.splitlines() if "error:" in line]


def test_loop_expanding_past_100000_operations(workdir, capsys):
    # 11^4 x 3 x 2 = 87,846 operations would pass; 11^5 x 2 is refused at the outer loop
    task = workdir / "big.task"
    task.write_text(
        'scene "scenes/cubes_22.yaml"\n'
        "let cs = objects on side_table_left\n"
        "let ds = objects on side_table_right\n"
        "let all = [cube_1, cube_2]\n"
        "for a in zip(cs, ds):\n"
        "    for b in zip(cs, ds):\n"
        "        for c in zip(cs, ds):\n"
        "            for d in zip(cs, ds):\n"
        "                for e in cs:\n"
        "                    open left\n"
        "                    close left\n"
    )
    assert main(["validate", str(task)]) == 1
    err = _errors(capsys)
    assert len(err) == 1 and err[0].startswith(f"{task}:5:1: error: the script expands to more than 100,000 operations"), err


def test_include_depth_over_32(workdir, capsys):
    for k in range(40):
        (workdir / f"inc_{k}.task").write_text(f'include "inc_{k + 1}.task"\n' if k < 39 else "open left\n")
    task = workdir / "deep.task"
    task.write_text('scene "scenes/cubes_22.yaml"\ninclude "inc_0.task"\n')
    assert main(["validate", str(task)]) == 1
    err = _errors(capsys)
    assert len(err) == 1 and "includes nested deeper than 32" in err[0], err


def test_scene_with_more_than_10000_bodies(tmp_path):
    scene = {
        "name": "big",
        "obstacles": [],
        "slots": [{"name": f"s{i}", "pose": {"x": 0.5, "y": 0.0, "z": 0.8}} for i in range(MAX_BODIES + 1)],
    }
    path = tmp_path / "big.yaml"
    path.write_text(yaml.safe_dump(scene, default_flow_style=True, width=10**6))
    with pytest.raises(InputFileError, match="10,001 obstacles, objects and slots: more than 10,000"):
        load_scene(path)


def test_blocks_nested_too_deeply():
    text = 'scene "a.yaml"\n' + "".join("    " * k + f"for x{k} in [a]:\n" for k in range(600)) + "    " * 600 + "open left\n"
    with pytest.raises(DSLError, match="blocks nested more than 64 levels deep"):
        parse(text)


def test_the_same_error_in_a_loop_is_reported_once(workdir, capsys):
    task = workdir / "loop.task"
    task.write_text('scene "scenes/cubes_22.yaml"\nfor c in [cube_1, cube_2, cube_3]:\n    grab left cube_99\n')
    assert main(["validate", str(task)]) == 1
    err = _errors(capsys)
    assert len(err) == 1 and "unknown object 'cube_99'" in err[0], err

"""The command line: help, summaries, exit codes, one clear message per problem."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from executor.cli import main

ROOT = Path(__file__).resolve().parent.parent
BAD = sorted((ROOT / "tests" / "scenes_bad").glob("*.yaml"))


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "executor.cli", *args], capture_output=True, text=True, cwd=ROOT, timeout=300)


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    for cmd in ("robot", "bench", "reach"):
        assert cmd in out


def test_bad_usage_exits_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["robot", "--bogus"])
    assert e.value.code == 2


def test_robot_summary(capsys):
    assert main(["robot", "--scene", str(ROOT / "tasks/scenes/cubes_22.yaml")]) == 0
    out = capsys.readouterr().out
    assert "left_arm (7)" in out and "torso_4 = -1 * (torso_2 + torso_3)" in out
    assert out.count("ok, collision-free") == 4  # in cubes_22 (crossing_5_5 touches its cubes only in the crossing scene)
    assert "right_tcp" in out and "collision bodies (34" in out


@pytest.mark.parametrize("cmd", [["robot", "--scene"], ["bench", "collision", "--checks", "10", "--scene"], ["reach", "--scene"]])
@pytest.mark.parametrize("path", BAD[:4] + BAD[-3:], ids=[p.stem for p in BAD[:4] + BAD[-3:]])
def test_bad_scene_through_every_command(cmd, path, capsys):
    code = main([*cmd, str(path)])
    err = capsys.readouterr().err
    assert code == 1
    assert "Traceback" not in err
    lines = [line for line in err.strip().splitlines() if line]
    assert lines and all(str(path) in line for line in lines)


def test_bad_scene_subprocess_has_no_traceback():
    r = run("robot", "--scene", str(ROOT / "tests/scenes_bad/unknown_key.yaml"))
    assert r.returncode == 1 and "Traceback" not in r.stderr and "unknown key" in r.stderr


def test_missing_scene_file(capsys):
    assert main(["robot", "--scene", "no/such/scene.yaml"]) == 1
    assert "cannot read file" in capsys.readouterr().err


def test_bench_ik_json(tmp_path, capsys):
    out = tmp_path / "ik.json"
    assert main(["bench", "ik", "--poses", "200", "--numerical-poses", "10", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    for key in ("analytical_solves_per_s", "numerical_solves_per_s", "analytical_success_rate"):
        assert isinstance(figures[key], float)
    assert figures["analytical_success_rate"] >= 0.99
    assert "thesis" in figures


def test_bench_collision_json(tmp_path, capsys):
    out = tmp_path / "c.json"
    assert main(["bench", "collision", "--checks", "300", "--repeats", "1", "--edges", "60", "--objects", "40", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert figures["full_checks_per_s"] > 0 and figures["group_checks_per_s"] > 0
    assert figures["edges_fast_states_per_s"] > 0 and figures["edges_40_fast_states_per_s"] > 0
    assert figures["edges_40_fast_slowdown"] == figures["edges_fast_states_per_s"] / figures["edges_40_fast_states_per_s"]
    assert "fast core with 40 cubes" in capsys.readouterr().out


def test_bench_collision_refuses_more_cubes_than_the_tables_hold(capsys):
    assert main(["bench", "collision", "--objects", "100,300"]) == 2
    err = capsys.readouterr().err
    assert "from 1 to 224" in err and "Traceback" not in err


def test_reach_writes_map_and_csv(tmp_path, capsys):
    png = tmp_path / "reach.png"
    code = main(
        [
            "reach",
            "--scene",
            str(ROOT / "tasks/scenes/table_carafe.yaml"),
            "--arm",
            "right",
            "--out",
            str(png),
            "--grid",
            "0.2",
            "--angle-step",
            "10",
        ]
    )
    assert code == 0
    assert png.stat().st_size > 1000
    rows = (tmp_path / "reach.csv").read_text().splitlines()
    assert rows[0].startswith("x_m,y_m,reachable_fraction") and len(rows) > 5
    fractions = [float(r.split(",")[2]) for r in rows[1:]]
    assert 0 < max(fractions) <= 1 and min(fractions) == 0  # far corners are out of reach


@pytest.mark.parametrize("option", ["--report", "--trajectory", "--replay", "--timeline"])
def test_unwritable_output_is_refused_before_planning(option, tmp_path, capsys):
    code = main(["run", str(ROOT / "tasks/crossing.task"), option, str(tmp_path / "missing" / "out")])
    err = capsys.readouterr().err
    assert code == 2 and f"{option} " in err and "does not exist" in err and "Traceback" not in err


def test_help_is_fast_to_import():
    """`bimanual --help` imports none of the heavy modules (issue 10.15): numba, pinocchio, OMPL."""
    r = subprocess.run(
        [sys.executable, "-c", "import sys; from executor.cli import main\ntry: main(['--help'])\nexcept SystemExit: pass\n"
         "print(sorted(m for m in ('numba', 'pinocchio', 'ompl', 'matplotlib', 'lark') if m in sys.modules))"],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert r.stdout.strip().splitlines()[-1] == "[]", r.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["bench", "ik", "--poses", "0"], "argument --poses: 0 must be at least 1"),
        (["bench", "validate", "--sizes", "abc"], "argument --sizes: 'abc' is not a whole number"),
        (["bench", "planning", "--resolution", "nan"], "argument --resolution: nan must be a positive number"),
        (["run", "tasks/crossing.task", "--resolution", "0"], "argument --resolution: 0 must be a positive number"),
    ],
)
def test_bad_numbers_are_usage_errors(args, message):
    r = run(*args)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_benchmarks_run_from_any_folder(tmp_path):
    r = subprocess.run([sys.executable, "-m", "executor.cli", "bench", "collision", "--checks", "50", "--repeats", "1"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300, env={**os.environ, "PYTHONPATH": str(ROOT)})  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "checks/s" in r.stdout


def test_a_closed_pipe_ends_our_process_with_141():
    """Issue 20.16: `bimanual validate ... | head -c0` -- our own process, its exit code 128 +
    SIGPIPE, and no traceback (the reader is gone before the output is written)."""
    import os
    import subprocess
    import sys

    r, w = os.pipe()
    os.close(r)  # the reader is gone: the first write meets a closed pipe
    proc = subprocess.Popen([sys.executable, "-m", "executor.cli", "validate", str(ROOT / "tasks" / "crossing.task"), "--json"],
                            stdout=w, stderr=subprocess.PIPE, cwd=ROOT)  # fmt: skip
    os.close(w)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 141, (proc.returncode, err)
    assert b"Traceback" not in err

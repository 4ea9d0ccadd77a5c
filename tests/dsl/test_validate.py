"""bimanual validate on the task scripts: valid, strategies predicted, JSON shape."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executor.cli import main

ROOT = Path(__file__).resolve().parents[2]
TASKS = sorted((ROOT / "tasks").glob("*.task"))


@pytest.mark.parametrize("path", TASKS, ids=[p.stem for p in TASKS])
def test_every_task_validates(path, capsys):
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err


def test_dlr_logo_uses_all_three_strategies(capsys):
    assert main(["validate", str(ROOT / "tasks/dlr_logo.task"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is True and out["errors"] == []
    strategies = {s["strategy"] for s in out["steps"]}
    assert {"parallel", "joint", "sequential"} <= strategies
    for s in out["steps"]:
        assert set(s) >= {"index", "line", "op", "strategy", "reason"} and s["reason"]


def test_verbose_prints_time(capsys):
    assert main(["validate", str(ROOT / "tasks/crossing.task"), "--verbose"]) == 0
    assert "validated in" in capsys.readouterr().out


def test_fmt_check(capsys):
    assert main(["fmt", "--check", str(ROOT / "tasks/dlr_logo.task")]) == 0

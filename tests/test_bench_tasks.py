"""bimanual bench tasks: runs each strategy, reports honest failures, writes flat figures."""

from __future__ import annotations

import json

from executor.cli import main


def test_bench_tasks_crossing(tmp_path, capsys):
    out = tmp_path / "t.json"
    assert main(["bench", "tasks", "--tasks", "crossing", "--strategies", "auto,parallel", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert figures["crossing.auto.success"] == 1.0 and figures["crossing.auto.collisions"] == 0.0
    assert figures["crossing.parallel.success"] == 0.0  # crossed targets lie behind the wall
    assert figures["crossing.auto.total_s"] == figures["crossing.auto.planning_s"] + figures["crossing.auto.motion_s"]
    assert "crossing.joint.planning_s" in figures["thesis"]
    text = capsys.readouterr().out
    assert "FAILED" in text and "goal in collision" in text


def test_bench_tasks_bad_names(capsys):
    assert main(["bench", "tasks", "--tasks", "nope"]) == 2
    assert "available: " in capsys.readouterr().err
    assert main(["bench", "tasks", "--strategies", "fast"]) == 2
    assert main(["bench", "tasks", "--tasks", "crossing", "--repeat", "0"]) == 2


def test_bench_tasks_repeat_quotes_the_median_and_its_range(tmp_path, capsys):
    out = tmp_path / "t.json"
    assert main(["bench", "tasks", "--tasks", "crossing", "--strategies", "auto", "--repeat", "3", "--json", str(out)]) == 0
    f = json.loads(out.read_text())
    assert f["crossing.auto.planning_min_s"] <= f["crossing.auto.planning_s"] <= f["crossing.auto.planning_max_s"]
    text = capsys.readouterr().out
    assert "median of 3 runs" in text and "different motion" not in text  # the same seed, the same motion

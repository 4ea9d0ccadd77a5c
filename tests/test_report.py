"""The run report's record and totals (executor/report.py): every figure a user reads in the
report -- per strategy, in all, in the JSON file -- is the sum (or the largest) of its steps'."""

from __future__ import annotations

import json
from types import SimpleNamespace

from executor.report import RunReport, StepReport, merge_physics


def _step(i, strategy, planning, execution, status="ok", collisions=0, restarts=0):
    s = StepReport(i, 10 + i, f"op {i}", ["left"], strategy, "why")
    s.planning_s, s.execution_s, s.status, s.worker_restarts = planning, execution, status, restarts
    s.collisions = [{"t_s": 0.5, "a": f"a{k}", "b": "b"} for k in range(collisions)]
    return s


def _report():
    r = RunReport("t.task", 3, "auto", "RRTConnect", wall_s=9.5)
    r.steps = [
        _step(0, "parallel", 1.0, 10.0),
        _step(1, "parallel", 2.0, 20.0, restarts=2),
        _step(2, "joint", 4.0, 40.0, status="failed", collisions=3),
        _step(3, "sequential", 8.0, 80.0, status="cancelled", restarts=1),
        _step(4, "single", 16.0, 160.0, collisions=1),  # a one-arm step: in the totals, under no strategy
    ]
    r.steps[1].plan_ahead_saved_s, r.steps[3].plan_ahead_saved_s = 0.5, 0.25
    return r


def test_totals_sum_the_steps_and_split_them_by_strategy():
    t = _report().totals()
    assert t["planning_s"] == 31.0 and t["execution_s"] == 310.0
    assert t["wall_s"] == 9.5 and t["steps"] == 5 and t["failed"] == 2  # failed and cancelled are not ok
    assert t["worker_restarts"] == 2  # the most any step needed, not their sum
    assert t["collisions"] == 4
    assert t["by_strategy"] == {
        "parallel": {"steps": 2, "planning_s": 3.0, "execution_s": 30.0},
        "joint": {"steps": 1, "planning_s": 4.0, "execution_s": 40.0},
        "sequential": {"steps": 1, "planning_s": 8.0, "execution_s": 80.0},
    }
    # thesis 7.1: planning step k+1 during step k's motion saves min(plan k+1, motion k): 2 + 4 + 8 + 16
    assert t["plan_ahead_saving_s"] == 30.0 and t["plan_ahead_saved_s"] == 0.75
    slow = _report()
    slow.steps[2].execution_s = 1.0  # a short motion: only that much of step 3's planning hides behind it
    assert slow.totals()["plan_ahead_saving_s"] == 2 + 4 + 1 + 16
    empty = RunReport("t.task", 1, "auto", "RRTConnect").totals()
    assert empty["worker_restarts"] == 0 and empty["steps"] == 0 and empty["failed"] == 0 and empty["planning_s"] == 0
    assert empty["plan_ahead_saving_s"] == 0.0 and empty["plan_ahead_saved_s"] == 0.0


def test_the_json_file_holds_every_field_and_the_totals(tmp_path):
    r = _report()
    r.success, r.interrupted, r.cancelled, r.timing, r.notes, r.physics = False, True, True, "segments", ["n1"], {"p": 1}
    path = tmp_path / "sub" / "r.json"
    path.parent.mkdir()
    r.write(path)
    text = path.read_text()
    assert text.endswith("}\n") and text.startswith('{\n  "task"')  # indented, one document, a final newline
    d = json.loads(text)
    assert (d["task"], d["seed"], d["strategy_override"], d["planner"], d["timing"]) == ("t.task", 3, "auto", "RRTConnect", "segments")
    assert (d["success"], d["interrupted"], d["cancelled"], d["notes"], d["physics"]) == (False, True, True, ["n1"], {"p": 1})
    assert d["totals"] == json.loads(json.dumps(r.totals()))
    assert [s["index"] for s in d["steps"]] == [0, 1, 2, 3, 4] and d["steps"][2]["status"] == "failed"
    assert d["steps"][2]["collisions"][0] == {"t_s": 0.5, "a": "a0", "b": "b"}
    assert list(tmp_path.joinpath("sub").iterdir()) == [path]  # no temporary file left


def test_a_step_counts_the_corners_of_every_path_it_executes():
    s = StepReport(0, 1, "op", ["left", "right"], "parallel", "why")
    s.add_paths(SimpleNamespace(corners=3, corner_stops=1, max_deviation_rad=0.05), SimpleNamespace(corners=2, corner_stops=0, max_deviation_rad=0.02))
    s.add_paths()
    s.add_paths(SimpleNamespace(corners=1, corner_stops=1, max_deviation_rad=0.01))
    assert (s.corners, s.corner_stops, s.max_deviation_rad) == (6, 2, 0.05)


def _phys(tcp, slip, contacts=(), pushed=(), marks=(), physical=1.0, split=None):
    out = {"tcp_error": tcp, "slip_mm": slip, "contacts": list(contacts), "pushed": list(pushed), "marks": list(marks), "physical_s": physical}
    if split is not None:
        out["sag_split"] = split
    return out


def test_a_steps_physics_keeps_the_worst_of_its_motions():
    assert merge_physics(None, None) is None
    first = _phys({"left": {"max_mm": 2.0, "rms_mm": 1.0}}, {"cube": 0.5}, [{"link": "f1", "other": "cube"}], [{"object": "c"}], [1], 1.25,
                  {"left": {"own_mm": 1.0, "other_mm": 3.0}})  # fmt: skip
    acc = merge_physics(None, first)
    assert acc == first and acc is not first  # a copy: the motion's own record is left alone
    acc["tcp_error"]["left"]["max_mm"] = 99.0
    assert first["tcp_error"]["left"]["max_mm"] == 2.0  # ... to its depth
    acc["tcp_error"]["left"]["max_mm"] = 2.0
    assert merge_physics(acc, None) is acc
    second = _phys(
        {"left": {"max_mm": 1.0, "rms_mm": 4.0}, "right": {"max_mm": 7.0, "rms_mm": 2.0}},
        {"cube": 0.25, "tray": 3.0},
        [{"link": "f1", "other": "cube"}, {"link": "f2", "other": "table"}],
        [{"object": "d"}],
        [2],
        0.5,
        {"left": {"own_mm": 5.0, "other_mm": 1.0}, "right": {"own_mm": 2.0}},
    )
    out = merge_physics(acc, second)
    assert out["tcp_error"] == {"left": {"max_mm": 2.0, "rms_mm": 4.0}, "right": {"max_mm": 7.0, "rms_mm": 2.0}}
    assert out["slip_mm"] == {"cube": 0.5, "tray": 3.0}
    assert out["contacts"] == [{"link": "f1", "other": "cube"}, {"link": "f2", "other": "table"}]  # each pair once
    assert out["pushed"] == [{"object": "c"}, {"object": "d"}] and out["marks"] == [1, 2]
    assert out["physical_s"] == 1.75
    assert out["sag_split"] == {"left": {"own_mm": 5.0, "other_mm": 3.0}, "right": {"own_mm": 2.0}}
    plain = merge_physics(_phys({}, {}, physical=0.1234), _phys({}, {}, physical=0.0004))
    assert plain["physical_s"] == 0.124 and "sag_split" not in plain and plain["marks"] == []
    # small figures first seen in a later motion stay as they are (nothing is invented below them)
    old = {"tcp_error": {}, "slip_mm": {}, "contacts": [], "pushed": [], "physical_s": 0.0}  # no marks yet
    new = {"tcp_error": {"left": {"max_mm": 0.5, "rms_mm": 0.25}}, "slip_mm": {"cube": 0.5}, "contacts": [], "pushed": [],
           "physical_s": 0.0, "sag_split": {"left": {"own_mm": 0.5}}}  # fmt: skip
    out = merge_physics(old, new)
    assert out["tcp_error"]["left"] == {"max_mm": 0.5, "rms_mm": 0.25} and out["slip_mm"] == {"cube": 0.5}
    assert out["sag_split"] == {"left": {"own_mm": 0.5}} and out["marks"] == []

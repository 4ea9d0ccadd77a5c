"""The executor end to end: worlds in sync, virtual placement, faults, reports, determinism."""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from executor.cli import main
from executor.load import load_task
from executor.runner import Runner
from executor.settings import RunSettings
from executor.worker import WorkerHandle, plan_with_retry
from planners.request import PlanRequest, PoseGoal
from robots.grasping import grasp_poses

ROOT = Path(__file__).resolve().parent.parent
# the crossing (parallel, sequential, joint steps) on both robots: Justin and the dual Panda
CROSSINGS = pytest.mark.parametrize("crossing", ["tasks/crossing.task", "tasks/panda/crossing.task"], ids=["justin", "panda_dual"])


@pytest.fixture(scope="module", params=["tasks/crossing.task", "tasks/panda/crossing.task"], ids=["justin", "panda_dual"])
def crossing_runner(request):
    task = load_task(ROOT / request.param)
    runner = Runner(task, RunSettings(seed=1, strategy="sequential"))
    runner.start_workers()
    yield runner
    runner.stop_workers()


@CROSSINGS
def test_workers_plan_in_the_masters_world(crossing):
    """Thesis 5.1.3: before a planning phase, both workers' worlds are set to the master's.

    Nothing here synchronises them: what each worker holds after the step is the world the
    runner gave it to plan in, and that must be the master's world before the step.
    """
    task = load_task(ROOT / crossing)
    runner = Runner(task, RunSettings(seed=1))
    runner.start_workers()
    try:
        before = runner.world.snapshot()
        rep = runner.run_step(task.graph.steps[0])
        assert rep.status == "ok" and rep.strategy == "parallel", rep.message
        assert rep.planner_overlap_s > 0  # the two plans really ran at the same time
        left, right = runner.workers["left"].state(), runner.workers["right"].state()
        assert left == before and right == before
        assert runner.world.snapshot() != before  # the step changed the master (so the check above can fail)
        assert runner.world.state.held_by("left") == "cube_left" and runner.world.state.held_by("right") == "cube_right"
    finally:
        runner.stop_workers()


def test_virtual_placement_in_sequential_step(crossing_runner):
    r = crossing_runner
    steps = r.task.graph.steps
    assert r.run_step(steps[0]).status == "ok"
    rep = r.run_step(steps[1])
    assert rep.status == "ok" and rep.strategy == "sequential", rep.message
    first = "left" if rep.reason.find("left arm first") >= 0 else "right"
    second = "right" if first == "left" else "left"
    # the second arm planned in a world where the first arm's cube already lay at its target
    second_world = r.workers[second].state()
    cube = f"cube_{first}"
    slot = r.scene.slot(f"cross_{first}")
    assert second_world.holder_of(cube) is None
    np.testing.assert_allclose(second_world.objects[cube].position[:2], slot.pose.position[:2], atol=0.05)
    assert r.world.state.objects[cube].position == pytest.approx(second_world.objects[cube].position, abs=1e-9)


def test_worker_killed_mid_plan_is_restarted(spec, scenes):
    scene = scenes["shelf"]
    w = WorkerHandle("test", scene.file)
    try:
        state = scene.initial_state(dict(zip(spec.joint_names, spec.configuration(scene.start), strict=True)))
        w.sync(state)
        goal = PoseGoal({"right": grasp_poses(scene.object("teabox"), step_deg=10.0)})
        req = PlanRequest(
            ("right_arm",), spec.configuration(scene.start), goal, state, allowed=(("teabox", "right"),), deadline_s=1.0, seed=1
        )
        pid = w.pid
        threading.Timer(0.3, lambda: os.kill(pid, 9)).start()
        t0 = time.perf_counter()
        ans = plan_with_retry(w, state, req)
        assert ans.restarted and w.restarts == 1 and w.pid != pid
        assert "re-planned after" in ans.result.message
        assert time.perf_counter() - t0 < 60
    finally:
        w.stop()


def test_hung_worker_is_detected(spec, scenes):
    scene = scenes["table_carafe"]
    w = WorkerHandle("hang", scene.file)
    try:
        state = scene.initial_state(dict(zip(spec.joint_names, spec.configuration(scene.start), strict=True)))
        w.sync(state)
        from executor.worker import Sleep

        w.conn.send(Sleep(30.0))  # busy: the plan below is not answered in time
        goal = PoseGoal({"right": grasp_poses(scene.object("carafe"), step_deg=30.0)})
        req = PlanRequest(
            ("right_arm",), spec.configuration(scene.start), goal, state, allowed=(("carafe", "right"),), deadline_s=0.5, seed=1
        )
        ans = plan_with_retry(w, state, req)
        assert ans.restarted and ans.result.solved
    finally:
        w.stop()


def test_report_written_for_a_failing_task(tmp_path, capsys):
    report = tmp_path / "r.json"
    code = main(["run", str(ROOT / "tasks/crossing.task"), "--deadline", "0.002", "--report", str(report)])
    assert code == 1
    data = json.loads(report.read_text())
    assert data["success"] is False
    assert data["steps"][-1]["status"] == "failed" and data["steps"][-1]["message"]
    assert data["totals"]["failed"] >= 1
    assert "FAILED" in capsys.readouterr().out


def test_invalid_task_is_not_planned(tmp_path, capsys):
    bad = tmp_path / "bad.task"
    bad.write_text(f'scene "{ROOT}/tasks/scenes/cubes_22.yaml"\ngrab left cube_99\n')
    assert main(["run", str(bad), "--report", str(tmp_path / "r.json")]) == 1
    assert "nothing was planned" in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()


def _run(args, tmp_path, name):
    out = tmp_path / f"{name}.json"
    assert main(["run", *args, "--report", str(out)]) == 0
    return json.loads(out.read_text())


@CROSSINGS
def test_same_seed_same_steps(tmp_path, capsys, crossing):
    a = _run([str(ROOT / crossing), "--seed", "3"], tmp_path, "a")
    b = _run([str(ROOT / crossing), "--seed", "3"], tmp_path, "b")
    assert [(s["op"], s["strategy"], s["path_length_rad"], s["execution_s"]) for s in a["steps"]] == [
        (s["op"], s["strategy"], s["path_length_rad"], s["execution_s"]) for s in b["steps"]
    ]


def test_dlr_logo_end_to_end(tmp_path, capsys):
    data = _run([str(ROOT / "tasks/dlr_logo.task"), "--seed", "1", "--trajectory", str(tmp_path / "t.json")], tmp_path, "dlr")
    assert data["success"] is True
    t = data["totals"]
    assert t["collisions"] == 0 and t["failed"] == 0 and t["steps"] == 23
    assert all(t["by_strategy"][s]["steps"] > 0 for s in ("parallel", "joint", "sequential"))
    for s in data["steps"]:
        assert set(s) >= {
            "index",
            "line",
            "op",
            "arms",
            "strategy",
            "reason",
            "planning_s",
            "execution_s",
            "path_length_rad",
            "status",
            "collisions",
        }
    frames = json.loads((tmp_path / "t.json").read_text())["frames"]
    assert frames and all(frames[k]["t_s"] <= frames[k + 1]["t_s"] for k in range(len(frames) - 1))
    assert len(frames[-1]["objects"]) == 22 and frames[-1]["held"] == []
    assert any(f["held"] for f in frames)
    out = capsys.readouterr().out
    assert "SUCCESS" in out and "totals:" in out
    # the same seed: the same steps, strategies and paths
    again = _run([str(ROOT / "tasks/dlr_logo.task"), "--seed", "1"], tmp_path, "dlr2")

    def key(d):
        return [(s["op"], s["strategy"], s["path_length_rad"], s["execution_s"]) for s in d["steps"]]

    assert key(again) == key(data)


def test_plan_ahead_plans_the_next_step_during_execution(tmp_path, capsys):
    task = ROOT / "examples/two_cubes.task"
    ahead = _run([str(task), "--seed", "2", "--plan-ahead"], tmp_path, "ahead")
    plain = _run([str(task), "--seed", "2"], tmp_path, "plain")
    assert ahead["totals"]["plan_ahead_saved_s"] > 0
    assert plain["totals"]["plan_ahead_saved_s"] == 0
    assert any(s["plan_ahead_saved_s"] > 0 for s in ahead["steps"])
    key = lambda d: [(s["op"], s["strategy"], s["path_length_rad"]) for s in d["steps"]]  # noqa: E731
    assert key(ahead) == key(plain)  # planned ahead from the predicted world: the same plans


@CROSSINGS
def test_plan_ahead_covers_every_strategy_and_changes_no_plan(crossing):
    """Crossing runs parallel, joint and sequential steps: each after the first is planned while the one before
    executes (thesis 7.1), and the run is the same run as without plan-ahead."""
    task = load_task(ROOT / crossing)
    plain = Runner(task, RunSettings(seed=1)).run()
    ahead = Runner(task, RunSettings(seed=1, plan_ahead=True)).run()
    assert plain.success and ahead.success
    assert sorted(s.strategy for s in ahead.steps) == ["joint", "parallel", "sequential"]
    assert all(s.plan_ahead_saved_s > 0 for s in ahead.steps[1:]), [s.plan_ahead_saved_s for s in ahead.steps]
    assert ahead.steps[0].plan_ahead_saved_s == 0  # nothing ran before the first step
    key = lambda r: [(s.strategy, s.path_length_rad, s.execution_s, s.corners) for s in r.steps]  # noqa: E731
    assert key(ahead) == key(plain)


@CROSSINGS
def test_second_arm_sets_off_while_the_first_retreats_when_that_is_free(crossing):
    """Sequential steps: the second arm's motion overlaps the first arm's retreat where the two
    together are collision-free (checked before, and again by the simulator), so the step is
    shorter than its three motions one after the other."""
    from executor.strategies.sequential import _free_together

    task = load_task(ROOT / crossing)
    rep = Runner(task, RunSettings(seed=1, strategy="sequential", keep_motions=True))
    report = rep.run()
    assert report.success
    overlapped = [s for s in report.steps if "sets off while" in s.reason]
    assert overlapped, [s.reason for s in report.steps]
    for s in overlapped:
        motions = [t for i, t in rep.motions if i == s.index and "_arm" in t.joint_names[0]]  # the hands' own motions aside
        assert len(motions) == 2  # the first arm's way there; then its retreat and the second arm, at once
        assert {j.split("_arm")[0] for j in motions[1].joint_names} == {"left", "right"}
    # more searches never lose an overlap one search had: where the second arm's shortest path
    # crosses the retreat, its first path runs (Justin's crossing: 6.70 s instead of 7.23 s)
    one = Runner(task, RunSettings(seed=1, strategy="sequential", searches=1)).run()
    assert {s.index for s in one.steps if "sets off while" in s.reason} <= {s.index for s in overlapped}
    assert sum(s.execution_s for s in report.steps) <= sum(s.execution_s for s in one.steps) + 1e-9
    # the check itself: standing still is free, a hand driven into the table is not
    import pinocchio as pin

    from planners.trajectory import Trajectory
    from robots.ik import IKSolver

    spec, world = task.spec, rep.world
    ik = IKSolver(spec, "right")
    names = tuple(spec.joint_names[i] for i in np.concatenate([spec.indices("left_arm"), spec.indices("right_arm")]))
    now = world.q[[spec.joint_index(j) for j in names]]
    sunk = now.copy()
    sunk[7:] = ik.solve(world.q, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best
    z = np.zeros((2, 14))
    assert _free_together(rep.ctx, world, Trajectory(names, np.array([0.0, 0.5]), np.array([now, now]), z, z, 0.01), ())
    assert not _free_together(rep.ctx, world, Trajectory(names, np.array([0.0, 0.5]), np.array([now, sunk]), z, z, 0.01), ())


def test_an_early_answer_for_another_world_is_dropped(spec, scenes):
    """Plan-ahead sent a request for a world that did not come about: the real request is planned anew."""
    from executor.ahead import PlanAhead, Recorded

    scene = scenes["table_carafe"]
    w = WorkerHandle("ahead", scene.file)
    try:
        ahead = PlanAhead({"right": w})
        state = scene.initial_state(dict(zip(spec.joint_names, spec.configuration(scene.start), strict=True)))
        goal = PoseGoal({"right": grasp_poses(scene.object("carafe"), step_deg=30.0)})
        base = PlanRequest(("right_arm",), spec.configuration(scene.start), goal, state, allowed=(("carafe", "right"),), seed=1)
        ahead.sync("right", state)
        ahead.recording = True
        with pytest.raises(Recorded):
            ahead.plan({"right": (state, base)})
        ahead.recording = False
        other = PlanRequest(base.groups, base.start, goal, state, allowed=base.allowed, seed=2)  # not what was sent
        got = ahead.plan({"right": (state, other)})["right"]
        assert got.result.solved and not ahead.pending and ahead.saved_s == 0
        fresh = plan_with_retry(w, state, other)
        np.testing.assert_array_equal(got.result.path, fresh.result.path)  # the answer to *this* request
        # the same request sent ahead is answered from the early plan
        ahead.recording = True
        with pytest.raises(Recorded):
            ahead.plan({"right": (state, other)})
        ahead.recording = False
        time.sleep(0.5)
        again = ahead.plan({"right": (state, other)})["right"]
        np.testing.assert_array_equal(again.result.path, fresh.result.path)
        assert ahead.saved_s > 0
    finally:
        w.stop()


def test_realtime_paces_execution_at_the_robots_speed():
    task = load_task(ROOT / "examples/two_cubes.task")
    t0 = time.perf_counter()
    rep = Runner(task, RunSettings(seed=1, realtime=True, plan_ahead=True)).run()
    wall = time.perf_counter() - t0
    motion = sum(s.execution_s for s in rep.steps)
    assert rep.success and motion > 2.0
    assert wall >= motion  # every motion took its own duration of wall-clock time


@CROSSINGS
def test_cancel_between_two_motions_keeps_what_the_last_clean_motion_did(crossing):
    """A sequential step cancelled after its first arm's motion: that arm's cube is down, the other is still held."""
    task = load_task(ROOT / crossing)
    cancel = threading.Event()

    def on_event(kind, data):
        if kind == "executing" and data["index"] == 1:
            cancel.set()  # during the first motion of the sequential step

    runner = Runner(task, RunSettings(seed=1), cancel=cancel, on_event=on_event)
    report = runner.run()
    assert report.cancelled and not report.success
    assert [s.status for s in report.steps] == ["ok", "cancelled"]
    state = runner.world.state
    held = [state.held_by(side) for side in ("left", "right")]
    assert held.count(None) == 1  # the first arm placed its cube, the second arm still holds its own
    placed = {"cube_left", "cube_right"} - set(held)
    (cube,) = placed
    slot = task.scene.slot("cross_left" if cube == "cube_left" else "cross_right")
    np.testing.assert_allclose(state.objects[cube].position[:2], slot.pose.position[:2], atol=0.01)

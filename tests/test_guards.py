"""Issue 20.19: tests that kill the plausible bugs a hand-made mutation probe found surviving in
the checks that guard users -- each test names the bug it catches (it passes on correct code
and fails with the bug in place)."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from executor.load import load_task
from executor.regions import regions_for
from executor.report import RunReport, StepReport
from executor.simulator import CHAIN_TOLERANCE, execute
from executor.world import World
from planners.smoothing import segment_states
from planners.trajectory import Trajectory
from robots.collision import CollisionChecker
from robots.fastcollide import FastChecker
from robots.world import Attachment, Pose

ROOT = Path(__file__).resolve().parent.parent


def _traj(spec, group: str, times, positions) -> Trajectory:
    names = tuple(spec.joint_names[i] for i in spec.indices(group))
    positions = np.asarray(positions, float)
    z = np.zeros_like(positions)
    return Trajectory(names, np.asarray(times, float), positions, z, z, 0.01)


def _world(spec, scene) -> World:
    return World(spec, scene, spec.configuration(scene.start))


def test_a_hand_may_not_place_an_object_it_does_not_hold(tmp_path, capsys):
    """Bug: a hand that holds cube_l1 may place cube_l2."""
    from executor.cli import main

    path = tmp_path / "t.task"
    path.write_text(f'scene "{ROOT / "tasks/scenes/handoff.yaml"}"\ngrab left cube_l1\nplace left cube_l2 at spot_l1\n')
    assert main(["validate", str(path), "--json"]) == 1
    errors = json.loads(capsys.readouterr().out)["errors"]
    assert any("does not hold cube_l2" in e["message"] and "cube_l1" in e["message"] for e in errors), errors


def _boundary(chk, q, idx, direction, res):
    """A free state and a colliding one on the line q + s * direction, closer than ``res``."""
    lo, hi = 0.0, 1.0
    at = lambda s: q[idx] + s * direction  # noqa: E731
    full = q.copy()
    full[idx] = at(hi)
    assert not chk.is_free(full)
    while np.linalg.norm(at(hi) - at(lo)) > 0.5 * res:
        mid = 0.5 * (lo + hi)
        full[idx] = at(mid)
        lo, hi = (mid, hi) if chk.is_free(full) else (lo, mid)
    return at(lo), at(hi)


def test_the_fast_core_checks_an_edges_end_state(spec, scenes):
    """Bug: the edge kernel never checks the end state (an edge shorter than the resolution has two)."""
    scene = scenes["table_carafe"]
    chk = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=["right_arm"])
    fast = FastChecker(chk)
    q = spec.configuration(scene.start)
    idx = spec.indices("right_arm")
    from robots.ik import IKSolver

    sunk = IKSolver(spec, "right").solve(q, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best  # hand in the table
    free_end, hit_end = _boundary(chk, q, idx, sunk - q[idx], math.radians(1.0))
    res = math.radians(1.0)
    assert fast.edge_free(q, idx, free_end, free_end, res)
    assert not fast.edge_free(q, idx, free_end, hit_end, res)  # only its end collides
    assert not fast.edge_free(q, idx, hit_end, free_end, res)  # only its start


def test_the_simulator_refuses_a_joint_below_its_lower_limit(spec, scenes):
    """Bug: the lower joint limits go unchecked (upper ones too, for symmetry)."""
    scene = scenes["crossing"]
    w = _world(spec, scene)
    idx = spec.indices("left_arm")
    for k, bound in ((0, spec.lower[idx[0]] - math.radians(0.5)), (0, spec.upper[idx[0]] + math.radians(0.5))):
        start = w.q[idx].copy()
        end = start.copy()
        end[k] = bound
        n = 400  # slow: no velocity limit is near
        path = np.array([start + (end - start) * s for s in np.linspace(0.0, 1.0, n)])
        ex = execute(w, _traj(spec, "left_arm", np.linspace(0.0, 40.0, n), path), math.radians(1.0))
        assert not ex.ok and any("outside" in p for p in ex.problems), ex.problems


def test_the_closed_chain_tolerates_half_a_degree_not_more(spec, scenes):
    """Bug: the closed chain's rotation limit is 28 deg instead of 0.5 deg."""
    scene = scenes["tray"]
    w = _world(spec, scene)
    from robots.kinematics import Kinematics

    kin = Kinematics(spec)
    tray = w.state.objects["tray_1"].to_se3()
    for side in spec.arms:
        w.state.attachments[side] = Attachment("tray_1", side, Pose.from_se3(kin.tcp_pose(w.q, side).inverse() * tray))
    idx = spec.indices("left_arm")
    still = _traj(spec, "left_arm", [0.0, 0.5], [w.q[idx], w.q[idx]])
    ok = execute(w.fork(), still, math.radians(1.0), (("tray_1", "left"), ("tray_1", "right")))
    assert ok.chain_error is not None and ok.chain_error[1] < 1e-9
    twisted = w.fork()  # the right hand holds it turned by 1 deg about the tray's own frame: no offset, only rotation
    att = twisted.state.attachments["right"]
    twisted.state.attachments["right"] = dataclasses.replace(
        att, tcp_T_object=Pose.from_se3(att.tcp_T_object.to_se3() * pin.SE3(pin.utils.rotate("z", math.radians(1.0)), np.zeros(3)))
    )
    ex = execute(twisted, still, math.radians(1.0), (("tray_1", "left"), ("tray_1", "right")))
    assert not ex.ok and any("closed chain breaks" in p for p in ex.problems), ex.problems
    assert CHAIN_TOLERANCE[1] == pytest.approx(math.radians(0.5))


def test_the_simulator_refuses_twice_the_velocity_limit(spec, scenes):
    """Bug: the simulator's velocity limit is 10x too loose."""
    scene = scenes["crossing"]
    w = _world(spec, scene)
    idx = spec.indices("left_arm")
    v = spec.velocity[idx[3]]
    t = np.linspace(0.0, 1.0, 201)
    path = np.repeat(w.q[idx][None], len(t), axis=0)
    amp = 2.0 * v / math.pi  # p(t) = amp (1 - cos 2 pi t) / 2: peak speed amp * pi = twice the limit
    path[:, 3] = w.q[idx][3] - amp * (1 - np.cos(2 * math.pi * t)) / 2
    ex = execute(w, _traj(spec, "left_arm", t, path), math.radians(1.0))
    assert not ex.ok and any("velocity" in p for p in ex.problems), ex.problems


def test_the_simulator_rechecks_the_last_sample(spec, scenes):
    """Bug: the collision re-check skips the last sample (the segment into it)."""
    scene = scenes["table_carafe"]
    w = _world(spec, scene)
    from planners.motion import EXECUTION_PADDING_SHARE
    from robots.ik import IKSolver

    chk = CollisionChecker(spec, scene, w.state, wall=False, padding=spec.padding_m * EXECUTION_PADDING_SHARE)  # the simulator's
    idx = spec.indices("right_arm")
    sunk = IKSolver(spec, "right").solve(w.q, pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([0.6, -0.3, 0.70]))).best
    free_end, hit_end = _boundary(chk, w.q, idx, sunk - w.q[idx], math.radians(1.0))
    start = w.q[idx].copy()
    n = 300
    path = np.array([start + (free_end - start) * s for s in np.linspace(0.0, 1.0, n)] + [hit_end])
    ex = execute(w, _traj(spec, "right_arm", np.linspace(0.0, 60.0, n + 1), path), math.radians(1.0))
    assert not ex.ok and ex.collisions, ex.problems


def test_the_reports_totals_count_collisions():
    """Bug: the report's total collisions is always 0."""
    r = RunReport("t.task", 1, "auto", "RRTConnect")
    s = StepReport(0, 3, "grab left cube", ["left"], "single", "one arm")
    s.status, s.collisions = "failed", [{"t_s": 0.1, "a": "left_arm_link7", "b": "object:cube"}, {"t_s": 0.1, "a": "x", "b": "y"}]
    r.steps.append(s)
    assert r.to_json()["totals"]["collisions"] == 2


def test_the_seed_reaches_the_run_and_its_planners(tmp_path):
    """Bug: --seed is ignored (the report, and every request's seed, follow it)."""
    from executor.runner import Runner
    from executor.settings import RunSettings

    out = tmp_path / "r.json"
    r = subprocess.run([sys.executable, "-m", "executor.cli", "run", "tasks/crossing.task", "--seed", "7", "--report", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["seed"] == 7
    task = load_task(ROOT / "tasks/crossing.task")
    step = task.graph.steps[0]
    seeds = {s: Runner(task, RunSettings(seed=s), predictions=[]).ctx.seed(step, 0) for s in (1, 2)}
    assert seeds[1] != seeds[2]


def test_an_include_through_a_symbolic_link_may_not_leave_the_root(tmp_path):
    """Bug: an include through a symbolic link leaves the root (the link's target is what counts)."""
    from executor.validation import validate

    root, outside = tmp_path / "root", tmp_path / "outside"
    (root / "scenes").mkdir(parents=True)
    outside.mkdir()
    (root / "scenes" / "crossing.yaml").write_text((ROOT / "tasks/scenes/crossing.yaml").read_text())
    (outside / "secret.task").write_text("home\n")
    (root / "inc.task").symlink_to(outside / "secret.task")  # inside the root by its name, outside by its target
    v = validate(root / "main.task", 'scene "scenes/crossing.yaml"\ninclude "inc.task"\n', root=root)
    messages = [d.message for d in v.errors]
    assert not v.valid and any("leaves" in m for m in messages), messages


def test_the_trajectory_file_is_written_atomically(tmp_path, monkeypatch):
    """Bug: the trajectory file is written in place (a crash leaves half a JSON document)."""
    from robots import textio

    path = tmp_path / "run_trajectory.json"
    path.write_text('{"old": true}\n')

    def broken_replace(src, dst):
        raise OSError("disk full (injected)")

    monkeypatch.setattr(textio.os, "replace", broken_replace)
    with pytest.raises(OSError):
        textio.write_atomic(path, json.dumps({"frames": list(range(10_000))}))
    assert json.loads(path.read_text()) == {"old": True}
    assert [p.name for p in tmp_path.iterdir()] == ["run_trajectory.json"]  # no temporary file left
    src = (ROOT / "executor/cli/run.py").read_text()
    assert "write_atomic(args.trajectory" in src  # the run's trajectory goes through it


def test_the_regions_follow_the_wall(spec, scenes):
    """Bug: the regions ignore where the wall stands."""
    scene = scenes["cubes_22"]
    base = regions_for(spec, scene)
    moved = dataclasses.replace(scene, wall=dataclasses.replace(scene.wall, center=(scene.wall.center[0], 0.10, scene.wall.center[2])))
    shifted = regions_for(spec, moved)
    assert shifted.wall_y == pytest.approx(base.wall_y + 0.10)
    for side in ("left", "right"):
        assert shifted.threshold(side) == pytest.approx(base.threshold(side) + 0.10)
    assert base.disjoint("left", base.threshold("left") + 0.01) and not shifted.disjoint("left", base.threshold("left") + 0.01)


def test_segment_states_and_the_fast_edge_sample_alike(spec, scenes):
    """Issue 20.16: the fast core checks an edge at the states coal checks (Euclidean spacing)."""
    scene = scenes["cubes_22"]
    chk = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    fast = FastChecker(chk)
    q = spec.configuration(scene.start)
    idx = np.concatenate([spec.indices(g) for g in spec.arm_groups])
    b = q[idx] + np.full(len(idx), math.radians(0.3))  # max step 0.3 deg, Euclidean 1.12 deg: two steps by L2, one by max
    fast.n_checks = 0
    fast.edge_free(q, idx, q[idx], b, math.radians(1.0))
    # segment_states leaves the start out (the previous segment's end); the edge checks it too
    assert fast.n_checks == len(segment_states(q[idx], b, math.radians(1.0))) + 1 == 3

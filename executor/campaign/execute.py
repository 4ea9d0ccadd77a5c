"""One campaign run, as a Ray task executes it: a task script through the Runner (exactly as
``bimanual run`` with the same seed and options), or one seeded run of a planning case
(exactly as ``bench planning``'s run with that seed).

A failure of any kind is a result -- a row with its status and message -- never an
exception out of the task: ``failed`` (a step could not be done), ``invalid`` (validation
refused the script), ``time limit`` (stopped before its next step or motion once the
campaign's time limit for one run passed), ``error`` (a bug: its message is kept).
"""

from __future__ import annotations

import hashlib
import math
import os
import socket
import threading
import time
import traceback
from argparse import Namespace
from pathlib import Path

import numpy as np


def execute(run: dict, time_limit_s: float) -> dict:
    """``run``: RunParams.as_dict(). The row's figures, status, steps, the digest of every
    executed path, and the run's report (JSON) for its artefact."""
    t0 = time.perf_counter()
    try:
        out = _task(run, time_limit_s) if run["kind"] == "task" else _case(run)
    except Exception as exc:  # a bug in a run must not stop the campaign: it is a row that says so
        out = {"status": "error", "success": False, "message": f"{type(exc).__name__}: {exc}", "figures": {},
               "detail": traceback.format_exc(limit=8)}  # fmt: skip
    out.setdefault("figures", {})
    out.update(host=socket.gethostname(), pid=os.getpid(), wall_s=time.perf_counter() - t0)
    return out


def _figures(report, n_steps: int, physics: bool) -> dict:
    """A task row's figures: the report's totals, steps per strategy, physics' summary."""
    totals = report.totals()
    figures = {"planning_s": totals["planning_s"], "motion_s": totals["execution_s"], "steps": n_steps,
               "steps_ok": sum(s.status == "ok" for s in report.steps), "collisions": totals["collisions"],
               "worker_restarts": totals["worker_restarts"], "plan_ahead_saving_s": totals["plan_ahead_saving_s"],
               "path_length_rad": sum(s.path_length_rad for s in report.steps)}  # fmt: skip
    for name, by in totals["by_strategy"].items():
        figures[f"{name}_steps"] = by["steps"]
    if physics:
        from executor.bench.physics import summary

        figures.update({k: float(v) for k, v in summary(report, n_steps).items() if isinstance(v, (int, float))})
    return figures


def _task(run: dict, time_limit_s: float) -> dict:
    from executor.classify import Strategy
    from executor.load import load_task
    from executor.predict import predict
    from executor.runner import Runner
    from executor.settings import DEFAULT_DEADLINE_S, RunSettings
    from planners.approach import APPROACH_M

    physics = run["sim"] == "physics"
    task = load_task(run["target"])
    if physics:
        from executor.physics import physics_task

        task = physics_task(task)
    forced = None if run["strategy"] == "auto" else Strategy(run["strategy"])
    predictions, kin = predict(task.graph, task.spec, task.scene, forced=forced)
    errors = [d for d in kin if d.severity == "error"]
    if errors:
        return {"status": "invalid", "success": False, "message": errors[0].message, "figures": {"steps": len(task.graph.steps)}}
    resolution = math.radians(run["resolution_deg"])
    settings = RunSettings(seed=run["seed"], strategy=run["strategy"], planner=run["planner"], deadline_s=run["deadline_s"] or DEFAULT_DEADLINE_S,
                           resolution_rad=resolution, timing=run["timing"], collision=run["collision"], keep_motions=True,
                           approach_m=APPROACH_M if physics else 0.0, searches=run.get("searches") and int(run["searches"]))  # fmt: skip
    sim = None
    if physics:
        from executor.physics import PhysicsSimulator

        sim = PhysicsSimulator(task.spec, task.scene, resolution, compensate=run["compensate"])
    cancel = threading.Event()
    timer = threading.Timer(time_limit_s, cancel.set)
    timer.daemon = True
    timer.start()
    workers = _workers(task.scene.file, task.spec.name, run["collision"])
    try:
        runner = Runner(task, settings, predictions=predictions, cancel=cancel, simulator=sim, workers=workers)
        report = runner.run()
    except BaseException:  # the workers may be mid-answer: the next run gets new ones
        _stop_workers()
        raise
    finally:
        timer.cancel()
    figures = _figures(report, len(task.graph.steps), physics)
    failed = next((s for s in report.steps if s.status != "ok"), None)
    status = "ok" if report.success else "time limit" if cancel.is_set() else "failed"
    message = f"step {failed.index} (line {failed.line}): {failed.message}" if failed else ""
    if status == "time limit":
        message = (
            f"stopped after {time_limit_s:g} s (the campaign's time_limit_s), {len(report.steps)} of {len(task.graph.steps)} steps run"
        )
    steps = [{"index": s.index, "op": s.op, "strategy": s.strategy, "status": s.status, "planning_s": s.planning_s, "motion_s": s.execution_s,
              "path_length_rad": s.path_length_rad} for s in report.steps]  # fmt: skip
    return {"status": status, "success": report.success, "message": message, "figures": figures, "steps": steps,
            "paths_digest": paths_digest(runner.motions), "report": report.to_json()}  # fmt: skip


_POOL: dict = {}  # (scene file, robot, collision back-end) -> this process's planner workers


def _workers(scene_file: str, robot: str, collision: str) -> dict:
    """The planner workers of this Ray worker process, kept from run to run (as a served
    robot keeps them: synchronised before every planning phase, drained after a run), so a
    run pays no process start-up; one scene's at a time."""
    from executor.worker import WorkerHandle

    key = (str(Path(scene_file).resolve()), robot, collision)
    if key not in _POOL:
        _stop_workers()
        handles = {side: WorkerHandle(side, key[0], robot, start=False, collision=collision) for side in ("left", "right")}
        WorkerHandle.start_all(list(handles.values()))
        _POOL[key] = handles
    return _POOL[key]


def _stop_workers() -> None:
    for handles in _POOL.values():
        for w in handles.values():
            w.stop()
    _POOL.clear()


def paths_digest(motions) -> str:
    """A hash of every executed trajectory (step, joints, positions to 1e-9 rad): equal digests,
    equal motions -- how a campaign row is compared with ``bimanual run``."""
    h = hashlib.sha256()
    for index, traj in motions:
        h.update(f"{index}:{','.join(traj.joint_names)}:".encode())
        h.update(np.round(np.asarray(traj.positions, dtype=float), 9).tobytes())
    return h.hexdigest()[:24]


# -- planning cases ----------------------------------------------------------------------------
_CTX = {}  # one robot model and its planners per worker process, reused by every case run


def _case(run: dict) -> dict:
    from executor.bench.planning import CASES, _Ctx, _make_req, case_runs
    from executor.progress import Progress
    from robots.spec import load_robot

    case = next(c for c in CASES if c.name == run["target"])
    if "ctx" not in _CTX:
        _CTX["ctx"] = _Ctx(load_robot())
    ctx = _CTX["ctx"]
    ctx.scene(case.scene)
    if (case.scene, run["collision"]) not in _CTX:  # the compiled kernels loaded before anything is timed
        ctx.planners[case.scene].warm_up(run["collision"])
        _CTX[(case.scene, run["collision"])] = True
    args = Namespace(seed=run["seed"], runs=1, planner=run["planner"], search_only=not run["over_the_top"], resolution=run["resolution_deg"],
                     deadline=run["deadline_s"], backend=run["collision"])  # fmt: skip
    if case.custom is not None:  # a coupled step (hand-over, tray carry): its own figures
        stats = case.custom(ctx, case, args, Progress(1, case.name, enabled=False), _make_req(args))
        solved = stats["success_rate"] == 1.0
        figures = {
            "planning_s": stats["median_all_runs_s"],
            **{k: v for k, v in stats.items() if isinstance(v, (int, float)) and math.isfinite(v)},
        }
        return {"status": "ok" if solved else "failed", "success": solved, "message": "" if solved else ", ".join(stats.get("_statuses", {})),
                "figures": figures}  # fmt: skip
    record = next(iter(case_runs(ctx, case, args)), None)
    if record is None:
        return {"status": "failed", "success": False, "message": "no reachable set-up for this seed", "figures": {}}
    figures = {"planning_s": record["time_s"], "smoothing_s": record.get("smooth_s"), "motion_s": record.get("duration_s"),
               **{k: float(v) for k, v in record.items() if isinstance(v, (int, float)) and k not in ("time_s", "smooth_s", "duration_s")}}  # fmt: skip
    return {"status": "ok" if record["solved"] else "failed", "success": record["solved"], "message": "" if record["solved"] else record["status"],
            "figures": {k: v for k, v in figures.items() if v is not None}, "record": record}  # fmt: skip

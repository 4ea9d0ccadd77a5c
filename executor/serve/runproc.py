"""Served runs in a process of their own, kept warm (issue 20.13).

The simulator and the planners' manager never hold the server's interpreter lock, so
`/api/health` and the event stream answer while a run executes. One run process is kept
ready: its modules imported and its two planner workers started for the world's scene, so a
submitted run starts planning at once instead of after a process and two workers have
started (~1.5 s). It serves one run after the other:

* ``("prepare", scene_file, robot)`` -- start (or keep) planner workers for that scene;
* ``("run", spec)`` -- validate the script from the world it is handed, run it with the
  usual :class:`executor.runner.Runner` on the warm workers (workers for another scene are
  started for it), and send its step events, the frames recorded so far (with every
  finished step) and, at the end, the report and the world it left;
* ``("quit",)`` -- stop the workers and end.

The server replaces a process that died (executor/serve/pool.py); the run it was executing
is reported failed.
"""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Any


def serve_runs(conn, cancel) -> None:
    """The run process's loop; ``cancel``: the event the server sets to cancel the current run."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the server decides; its workers inherit this
    from executor.runner import Runner  # imported before the first run: that is the warmth
    from executor.validation import validate  # noqa: F401
    from executor.worker import WorkerHandle

    pools: dict[tuple[str, str], dict[str, WorkerHandle]] = {}

    def workers_for(scene_file: str, robot: str) -> dict[str, WorkerHandle]:
        key = (str(Path(scene_file).resolve()), robot)
        if key not in pools:
            for other in list(pools):  # one scene's workers at a time: a server serves one world
                for w in pools.pop(other).values():
                    w.stop()
            handles = {side: WorkerHandle(side, key[0], robot, start=False) for side in ("left", "right")}
            WorkerHandle.start_all(list(handles.values()))
            pools[key] = handles
            _warm_up(key[0], robot)
        return pools[key]

    conn.send(("ready",))
    try:
        while True:
            msg = conn.recv()
            if msg[0] == "quit":
                return
            if msg[0] == "prepare":
                workers_for(msg[1], msg[2])
                conn.send(("prepared",))
            elif msg[0] == "run":
                try:
                    _run(conn, msg[1], cancel, workers_for, Runner)
                except Exception as exc:  # a bug: said, and this process is replaced (its workers may be astray)
                    conn.send(("crashed", f"{type(exc).__name__}: {exc}"))
                    return
    except (EOFError, OSError):  # the server went away
        return
    finally:
        for handles in pools.values():
            for w in handles.values():
                w.stop()


def _warm_up(scene_file: str, robot: str) -> None:
    """What every run of this scene loads first, loaded now: the robot (kept: robots.spec caches
    it), the scene, the IK solvers and the collision model's robot part."""
    from executor.world import World, touch_at_start
    from robots.ik import IKSolver
    from robots.scene import load_scene
    from robots.spec import load_robot

    spec, scene = load_robot(robot), load_scene(scene_file)
    for side in spec.arms:
        IKSolver(spec, side)
    touch_at_start(World(spec, scene, spec.configuration(scene.start)))


def _run(conn, spec: dict[str, Any], cancel, workers_for, Runner) -> None:
    """One run: ``spec`` holds path, script, root, seed, strategy, initial world (or None)."""
    from executor.settings import RunSettings
    from executor.validation import validate
    from executor.view import trajectory
    from executor.world import World
    from robots.scene import load_scene
    from robots.spec import load_robot

    initial = None
    if spec["initial"] is not None:
        scene_file, q, state, released = spec["initial"]
        scene = load_scene(scene_file)
        initial = World(load_robot(scene.robot), scene, q)
        initial.q, initial.state, initial.released = q.copy(), state.copy(), dict(released)
    v = validate(Path(spec["path"]), spec["script"], root=Path(spec["root"]), strategy=spec["strategy"], initial=initial)
    if not v.valid or v.task is None:
        conn.send(("invalid", v.to_json()))
        return
    task = v.task
    sent = 0
    runner = None

    def on_event(kind: str, data: dict) -> None:
        nonlocal sent
        frames = []
        if kind in ("done", "failed", "cancelled") and runner is not None:
            frames, sent = runner.frames[sent:], len(runner.frames)
        conn.send(("event", kind, data, frames))

    sim, approach = None, 0.0
    if spec.get("sim") == "physics":  # MuJoCo, imported only for a physics run
        from executor.physics import PhysicsSimulator, physics_task
        from planners.approach import APPROACH_M

        task = physics_task(task)
        sim, approach = PhysicsSimulator(task.spec, task.scene, RunSettings().resolution_rad, record=True), APPROACH_M
    settings = RunSettings(seed=spec["seed"], strategy=spec["strategy"], record=True, approach_m=approach)
    workers = workers_for(str(task.scene.file), task.spec.name)
    runner = Runner(task, settings, predictions=v.predictions, initial=initial, cancel=cancel, on_event=on_event, workers=workers,
                    simulator=sim)  # fmt: skip
    origin = "the current world" if initial is not None else "the script's start"
    conn.send(("started", {"steps": len(task.graph.steps), "from": origin, **trajectory.header(task)}))
    report = runner.run()
    w = runner.world
    conn.send(
        (
            "result",
            report.to_json(),
            runner.frames[sent:],
            (str(Path(task.scene.file).resolve()), w.q.copy(), w.state.copy(), dict(w.released)),
        )
    )

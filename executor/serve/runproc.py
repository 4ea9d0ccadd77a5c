"""A served run in a process of its own, so that the simulator and the planners' manager never
hold the server's interpreter lock: `/api/health` and the event stream answer while it runs.

The child validates the script from the world it is handed, runs it with the usual
:class:`executor.runner.Runner` (whose planner workers are its own children) and sends
its step events, the frames recorded so far (with every finished step) and, at the end,
the report and the world it left, over a pipe.
"""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Any


def child(conn, spec: dict[str, Any], cancel) -> None:
    """The run process: ``spec`` holds path, script, root, seed, strategy, initial world (or None)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the server decides; its workers inherit this
    from executor.runner import Runner, RunSettings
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
    runner: Runner | None = None

    def on_event(kind: str, data: dict) -> None:
        nonlocal sent
        frames = []
        if kind in ("done", "failed", "cancelled") and runner is not None:
            frames, sent = runner.frames[sent:], len(runner.frames)
        conn.send(("event", kind, data, frames))

    settings = RunSettings(seed=spec["seed"], strategy=spec["strategy"], record=True)
    runner = Runner(task, settings, predictions=v.predictions, initial=initial, cancel=cancel, on_event=on_event)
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

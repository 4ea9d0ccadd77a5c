"""The served robot (thesis 6.2, TOP script server): one simulated robot, its world, a run queue.

Runs execute one at a time, in submission order, each in a process of its own
(executor/serve/runproc.py) that one thread of the server follows; each starts from the
world the previous one left (as on a real robot) unless it asks for a reset, or names
another scene. Validation and read-only requests never wait for a run: they read
snapshots taken under a lock that is held only while the world is swapped.
"""

from __future__ import annotations

import itertools
import logging
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executor.validation import Validation, validate
from executor.view import trajectory
from executor.world import World

log = logging.getLogger(__name__)

STATES = ("queued", "running", "succeeded", "failed", "cancelled")
MAX_EVENTS = 10_000  # per run: far more than any task's steps x 5


class InvalidScript(Exception):
    """A submitted script that does not validate: its ``validation`` says why."""

    def __init__(self, validation: Validation) -> None:
        super().__init__("the script is invalid")
        self.validation = validation


class Conflict(Exception):
    """A request that the served robot's state does not allow (one line)."""


@dataclass
class RunRecord:
    id: str
    script: str
    path: Path
    seed: int
    strategy: str
    reset: bool
    state: str = "queued"
    steps: int = 0
    step: int = 0
    report: dict | None = None
    events: list[dict] = field(default_factory=list)
    cancel: threading.Event = field(default_factory=threading.Event)
    created: float = field(default_factory=time.time)
    header: dict | None = None  # robot, task, scene, joint names: from the run process
    frames: list[dict] = field(default_factory=list)  # recorded so far
    stop: Any = None  # the run process's cancel event

    def push(self, kind: str, data: dict) -> None:
        if len(self.events) < MAX_EVENTS:
            self.events.append({"seq": len(self.events), "kind": kind, "wall": time.time(), **data})
        if kind in ("done", "failed", "cancelled"):
            self.step = int(data.get("index", self.step)) + 1

    @property
    def finished(self) -> bool:
        return self.state in ("succeeded", "failed", "cancelled")

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {"id": self.id, "state": self.state, "step": self.step, "steps": self.steps, "seed": self.seed,
                               "strategy": self.strategy, "path": str(self.path)}  # fmt: skip
        if self.report is not None:
            out["report"] = self.report
        return out


class RobotService:
    """One robot, its world and its queue of runs; thread-safe."""

    def __init__(self, root: Path, scene: str | None = None) -> None:
        self.root = root.resolve()
        self._lock = threading.Lock()
        self._queue: deque[RunRecord] = deque()
        self._wake = threading.Condition(self._lock)
        self.runs: dict[str, RunRecord] = {}
        self._ids = itertools.count(1)
        self.world: World | None = None  # None until the first run or reset
        self.scene_file: Path | None = None
        self._stop = False
        self._procs: dict = {}
        if scene is not None:
            self.reset(scene)
        self._thread = threading.Thread(target=self._loop, name="bimanual-runs", daemon=True)
        self._thread.start()

    # -- paths -------------------------------------------------------------------------------
    def inside(self, rel: str, suffix: str) -> Path:
        """``rel`` under the root (symbolic links resolved), with that suffix; Conflict otherwise."""
        p = Path(rel)
        if p.is_absolute() or not rel:
            raise Conflict(f"path {rel!r} must be relative to the server's root")
        full = (self.root / p).resolve()
        if not full.is_relative_to(self.root):
            raise Conflict(f"path {rel!r} leaves the server's root")
        if full.suffix != suffix:
            raise Conflict(f"path {rel!r} must end in {suffix}")
        return full

    def listing(self, suffix: str) -> list[str]:
        return sorted(
            str(p.relative_to(self.root)) for p in self.root.rglob(f"*{suffix}") if p.is_file() and p.resolve().is_relative_to(self.root)
        )

    # -- validation and submission ------------------------------------------------------------
    def validate(self, script: str, path: str, from_world: bool = False) -> Validation:
        """As `bimanual validate --json` (from the script's start), or from the current world as a run would."""
        full = self.inside(path, ".task")
        return validate(full, script, root=self.root, initial=self._initial_for(full, script, False) if from_world else None)

    def submit(self, script: str, path: str, seed: int = 1, strategy: str = "auto", reset: bool = False) -> RunRecord:
        full = self.inside(path, ".task")
        v = validate(full, script, root=self.root, strategy=strategy, initial=self._initial_for(full, script, reset))
        if not v.valid:
            raise InvalidScript(v)
        with self._lock:
            rec = RunRecord(f"r{next(self._ids)}", script, full, seed, strategy, reset, steps=len(v.task.graph.steps) if v.task else 0)
            self.runs[rec.id] = rec
            self._queue.append(rec)
            self._wake.notify()
        return rec

    def operation(self, op: str, arm: str | None, to: str | None) -> RunRecord:
        """An elementary operation (TOP): a one-line script on the current world, planned collision-free."""
        if self.scene_file is None:
            raise Conflict("the robot has no world yet: run a script or reset it to a scene first")
        if op == "move" and not to:
            raise Conflict("'move' needs 'to': a named configuration")
        if op != "home" and arm is None:
            raise Conflict(f"{op!r} needs 'arm': left or right")
        line = {"move": f"move {arm} to {to}", "home": f"home {arm or ''}".strip(), "open": f"open {arm}", "close": f"close {arm}"}[op]
        scene = self.scene_file.relative_to(self.root).as_posix()
        return self.submit(f'scene "{scene}"\n{line}\n', "_operation.task")

    def cancel(self, run_id: str) -> RunRecord:
        rec = self.get(run_id)
        rec.cancel.set()
        if rec.stop is not None:
            rec.stop.set()
        with self._lock:
            if rec.state == "queued":
                self._queue.remove(rec)
                rec.state = "cancelled"
                rec.push("end", {"state": "cancelled"})
        return rec

    def get(self, run_id: str) -> RunRecord:
        rec = self.runs.get(run_id)
        if rec is None:
            raise KeyError(run_id)
        return rec

    # -- the world -----------------------------------------------------------------------------
    def reset(self, scene: str | None = None) -> dict:
        from robots.scene import load_scene
        from robots.spec import load_robot

        path = self.inside(scene, ".yaml") if scene else self.scene_file
        if path is None:
            raise Conflict("no scene to reset to: name one")
        if self.busy:
            raise Conflict("a run is executing: cancel it or wait before resetting the world")
        sc = load_scene(path)
        spec = load_robot(sc.robot)
        with self._lock:
            self.world = World(spec, sc, spec.configuration(sc.start))
            self.scene_file = path
        return self.world_json()

    @property
    def busy(self) -> bool:
        return any(r.state == "running" for r in self.runs.values())

    def world_json(self) -> dict:
        with self._lock:
            w, scene = self.world, self.scene_file
        if w is None:
            return {"scene": None, "joints": {}, "objects": {}, "held": {}}
        snap = w.snapshot()
        return {
            "scene": scene.relative_to(self.root).as_posix() if scene else None,
            "joints": snap.joints,
            "objects": {k: v.to_json() for k, v in snap.objects.items()},
            "held": {side: snap.held_by(side) for side in w.spec.arms},
        }

    def _initial_for(self, full: Path, script: str, reset: bool) -> World | None:
        """The world a run starts from: the current one when the script's scene is the world's."""
        with self._lock:
            w, scene = self.world, self.scene_file
        if reset or w is None or scene is None:
            return None
        from dsl.parser import parse

        try:
            header = parse(script, str(full)).header
        except Exception:  # an invalid script is reported by validation itself
            return None
        named = (full.parent / header.scene).resolve() if header.scene else None
        return w if named == scene else None

    # -- the run thread ------------------------------------------------------------------------
    def _loop(self) -> None:
        while True:
            with self._lock:
                while not self._queue and not self._stop:
                    self._wake.wait(0.5)
                if self._stop:
                    return
                rec = self._queue.popleft()
                rec.state = "running"
            try:
                self._execute(rec)
            except Exception as exc:  # never lose the server to one run
                log.exception("run %s crashed", rec.id)
                rec.state = "failed"
                rec.report = rec.report or {"success": False, "notes": [f"internal error: {type(exc).__name__}: {exc}"], "steps": []}
            rec.push("end", {"state": rec.state})

    def _execute(self, rec: RunRecord) -> None:
        """Run ``rec`` in a process of its own (executor/serve/runproc.py) and follow it."""
        import multiprocessing as mp

        from executor.serve import runproc

        initial = self._initial_for(rec.path, rec.script, rec.reset)  # no run changes the world meanwhile: runs go one by one
        start = (str(self.scene_file), initial.q.copy(), initial.state.copy(), dict(initial.released)) if initial is not None else None
        ctx = mp.get_context("spawn")
        rec.stop = ctx.Event()
        if rec.cancel.is_set():
            rec.stop.set()
        parent, child_end = ctx.Pipe(duplex=False)
        spec = {
            "path": str(rec.path),
            "script": rec.script,
            "root": str(self.root),
            "seed": rec.seed,
            "strategy": rec.strategy,
            "initial": start,
        }
        proc = ctx.Process(target=runproc.child, args=(child_end, spec, rec.stop), name=f"run-{rec.id}")
        proc.start()
        child_end.close()
        self._procs[rec.id] = proc
        try:
            self._follow(rec, parent, proc)
        finally:
            self._procs.pop(rec.id, None)
            parent.close()
            proc.join(10)
            if proc.is_alive():
                proc.kill()

    def _follow(self, rec: RunRecord, conn, proc) -> None:
        while True:
            try:
                if not conn.poll(0.2):
                    if not proc.is_alive():
                        raise EOFError
                    continue
                msg = conn.recv()
            except (EOFError, OSError):
                rec.state = "failed"
                rec.report = {"success": False, "steps": [], "notes": [f"the run process died (exit code {proc.exitcode})"]}
                return
            if msg[0] == "invalid":  # the world changed since it was queued
                rec.state = "failed"
                rec.report = {"success": False, "steps": [], "errors": msg[1]["errors"],
                              "notes": ["invalid in the world the runs before it left: nothing was planned"]}  # fmt: skip
                return
            if msg[0] == "started":
                rec.header = msg[1]
                rec.push("started", {k: msg[1][k] for k in ("steps", "from")})
            elif msg[0] == "event":
                _, kind, data, frames = msg
                rec.frames.extend(frames)
                rec.push(kind, data)
            elif msg[0] == "result":
                _, report, frames, (scene_file, q, state, released) = msg
                rec.frames.extend(frames)
                rec.report = report
                self._set_world(Path(scene_file), q, state, released)
                rec.state = "cancelled" if report.get("cancelled") else "succeeded" if report.get("success") else "failed"
                return

    def _set_world(self, scene_file: Path, q, state, released) -> None:
        from robots.scene import load_scene
        from robots.spec import load_robot

        sc = load_scene(scene_file)
        w = World(load_robot(sc.robot), sc, q)
        w.q, w.state, w.released = q, state, released
        with self._lock:  # the robot is where the run left it (a failed step left it as before that step)
            self.world, self.scene_file = w, scene_file

    def trajectory(self, rec: RunRecord) -> dict | None:
        """The run's trajectory (so far, while it runs), in the viewer's format."""
        if rec.header is None or not rec.frames:
            return None
        steps = (rec.report or {}).get("steps") or [e for e in rec.events if e["kind"] in ("done", "failed", "cancelled")]
        steps = [{k: v for k, v in s.items() if k not in ("seq", "kind", "wall", "t_s")} for s in steps]
        head = {k: rec.header[k] for k in ("robot", "task", "scene", "joint_names")}
        return trajectory.make(head, rec.seed, rec.frames, steps)

    def close(self) -> None:
        with self._lock:
            self._stop = True
            self._wake.notify_all()
        for rec in self.runs.values():
            rec.cancel.set()
            if rec.stop is not None:
                rec.stop.set()
        for proc in list(self._procs.values()):
            proc.join(5)
            if proc.is_alive():
                proc.kill()

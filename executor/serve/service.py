"""The served robot (thesis 6.2, TOP script server): one simulated robot, its world, a run queue.

Runs execute one at a time in a thread of their own, in submission order; each starts
from the world the previous one left (as on a real robot) unless it asks for a reset, or
names another scene. Validation and read-only requests never wait for a run: they read
snapshots taken under a lock that a run holds only while it swaps the world.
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

from executor.predict import World
from executor.report import RunReport
from executor.runner import Runner, RunSettings
from executor.validation import Validation, validate
from executor.view import trajectory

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
    runner: Runner | None = None
    doc: dict | None = None  # the finished run's trajectory document

    def push(self, kind: str, data: dict) -> None:
        if len(self.events) < MAX_EVENTS:
            self.events.append({"seq": len(self.events), "kind": kind, "wall": time.time(), **data})
        if kind in ("done", "failed"):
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
    def validate(self, script: str, path: str) -> Validation:
        return validate(self.inside(path, ".task"), script, root=self.root)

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
        initial = self._initial_for(rec.path, rec.script, rec.reset)
        # validated again from the world as the runs before it left it
        v = validate(rec.path, rec.script, root=self.root, strategy=rec.strategy, initial=initial)
        if not v.valid or v.task is None:
            rec.state = "failed"
            rec.report = {"success": False, "steps": [], "errors": v.to_json()["errors"],
                          "notes": ["invalid in the world the runs before it left: nothing was planned"]}  # fmt: skip
            return
        task = v.task
        settings = RunSettings(seed=rec.seed, strategy=rec.strategy, record=True)
        runner = Runner(task, settings, predictions=v.predictions, initial=initial, cancel=rec.cancel, on_event=rec.push)
        rec.runner = runner
        rec.push("started", {"steps": len(task.graph.steps), "from": "the current world" if initial is not None else "the script's start"})
        report: RunReport = runner.run()
        with self._lock:  # the robot is where the run left it (a failed step left it as before that step)
            self.world = runner.world
            self.scene_file = Path(task.scene.file).resolve()
        rec.report = report.to_json()
        rec.doc = trajectory.document(task, report, runner.frames, rec.seed)
        rec.state = "cancelled" if report.cancelled else "succeeded" if report.success else "failed"

    def trajectory(self, rec: RunRecord) -> dict | None:
        """The run's trajectory (so far, while it runs)."""
        if rec.doc is not None:
            return rec.doc
        r = rec.runner
        if r is None or not r.frames:
            return None
        return trajectory.document(r.task, r.report, list(r.frames), rec.seed)

    def close(self) -> None:
        with self._lock:
            self._stop = True
            self._wake.notify_all()
        for rec in self.runs.values():
            rec.cancel.set()

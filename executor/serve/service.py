"""The served robot (thesis 6.2, TOP script server): one simulated robot, its world, a run queue.

Runs execute one at a time, in submission order, in a warm run process (executor/serve/pool.py,
runproc.py) that one thread of the server follows; each starts from the world the previous
one left (as on a real robot) unless it asks for a reset, or names another scene. Validation
and read-only requests never wait for a run: they read snapshots taken under a lock that is
held only while the world is swapped. The run history and the world live on disk
(executor/serve/store.py): memory stays flat however many runs a server does, and a
restarted server lists every earlier run and goes on from the world the last one left.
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

import numpy as np

from dsl.confine import under
from executor.serve.pool import RunPool
from executor.serve.store import RunStore
from executor.validation import Validation, validate
from executor.view import trajectory
from executor.world import World, touch_at_start
from robots.errors import InputFileError
from robots.kinematics import Kinematics
from robots.world import Pose, WorldState

log = logging.getLogger(__name__)

STATES = ("queued", "running", "succeeded", "failed", "cancelled")
MAX_EVENTS = 10_000  # per run: far more than any task's steps x 5
STATE_DIR = ".bimanual-serve"  # the run history's folder under the root, by default


class InvalidScript(Exception):
    """A submitted script that does not validate: its ``validation`` says why."""

    def __init__(self, validation: Validation) -> None:
        super().__init__("the script is invalid")
        self.validation = validation


class Conflict(Exception):
    """A request that the served robot's state does not allow (one line)."""


@dataclass
class RunRecord:
    """One run. While it is queued or running its events and frames are here (the live view
    reads them); once it has ended they, and its report, are on disk (:class:`RunStore`)."""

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
    stored: bool = False  # ended and written: events, frames and report are on disk only
    sim: str = "kinematic"  # kinematic | physics

    def push(self, kind: str, data: dict) -> None:
        if len(self.events) < MAX_EVENTS:
            self.events.append({"seq": len(self.events), "kind": kind, "wall": time.time(), **data})
        if kind in ("done", "failed", "cancelled"):
            self.step = int(data.get("index", self.step)) + 1

    @property
    def finished(self) -> bool:
        return self.state in ("succeeded", "failed", "cancelled")

    def summary(self) -> dict[str, Any]:
        return {"id": self.id, "state": self.state, "step": self.step, "steps": self.steps, "seed": self.seed,
                "strategy": self.strategy, "path": str(self.path), "sim": self.sim}  # fmt: skip

    def record(self) -> dict[str, Any]:
        """What ``record.json`` holds."""
        return {**self.summary(), "script": self.script, "reset": self.reset, "created": self.created}

    @staticmethod
    def from_record(r: dict[str, Any]) -> RunRecord:
        rec = RunRecord(r["id"], r["script"], Path(r["path"]), int(r["seed"]), r["strategy"], bool(r["reset"]), r["state"],
                        int(r["steps"]), int(r["step"]), created=float(r["created"]), sim=str(r.get("sim", "kinematic")))  # fmt: skip
        rec.stored = rec.finished
        return rec


class RobotService:
    """One robot, its world and its queue of runs; thread-safe."""

    def __init__(self, root: Path, scene: str | None = None, state: Path | None = None) -> None:
        """``scene``: the world to start in (relative to ``root``); None: the world the last run of
        this state folder left, if there is one. ``state``: the run history's folder
        (default: ``ROOT/.bimanual-serve``)."""
        self.root = root.resolve()
        self._lock = threading.Lock()
        self._queue: deque[RunRecord] = deque()
        self._wake = threading.Condition(self._lock)
        self.runs: dict[str, RunRecord] = {}
        self.store = RunStore(Path(state) if state is not None else self.root / STATE_DIR)
        self.world: World | None = None  # None until the first run or reset
        self.scene_file: Path | None = None
        self.restored: str | None = None  # what start-up took from the state folder (said by `serve`)
        self._stop = False
        self._running: dict = {}  # run id -> its run process, while it executes
        self.pool = RunPool()
        self._ids = itertools.count(self._recover() + 1)
        if scene is not None:
            self.reset(scene)
        else:
            self._restore_world()
        self._thread = threading.Thread(target=self._loop, name="bimanual-runs", daemon=True)
        self._thread.start()

    def _recover(self) -> int:
        """Every earlier run from the state folder; one that was executing or queued when the
        server stopped is marked failed with that reason. The highest run number."""
        top = 0
        for r in self.store.records():
            rec = RunRecord.from_record(r)
            if not rec.finished:
                why = ("the server stopped while this run was executing: it did not finish" if rec.state == "running"
                       else "the server stopped before this run started: submit it again")  # fmt: skip
                rec.state = "failed"
                events = [*self.store.events(rec.id), {"seq": 0, "kind": "end", "wall": time.time(), "state": "failed"}]
                self.store.save_end(rec.id, events, {"success": False, "steps": [], "notes": [why]}, None)
                self.store.save_record(rec.id, rec.record())
                rec.stored = True
            rec.script = ""  # on disk; a finished run's script is read from there
            self.runs[rec.id] = rec
            top = max(top, int(rec.id.lstrip("r") or 0))
        return top

    def _restore_world(self) -> None:
        w = self.store.world()
        if w is None:
            return
        try:
            path = self.inside(w["scene"], ".yaml")
            world = self._world_at(path, np.asarray(w["q"], float), WorldState.from_json(w["state"]), dict(w["released"]))
        except (Conflict, InputFileError, KeyError, ValueError, TypeError) as exc:
            log.warning("the stored world could not be restored (%s): starting without one", exc)
            return
        self._adopt(world, path)
        self.restored = f"the world as the last run left it ({w['scene']})"

    def _world_at(self, path: Path, q=None, state: WorldState | None = None, released: dict | None = None) -> World:
        """A world of the scene at ``path``: at its start (its contacts noted, 20.3), or the given one."""
        from robots.scene import load_scene
        from robots.spec import load_robot

        sc = load_scene(path)
        spec = load_robot(self.robot_of(sc))
        if q is None:
            world = World(spec, sc, spec.configuration(sc.start))
            touch_at_start(world)  # a start that rests fingers on an object may leave it
            return world
        world = World(spec, sc, q)
        world.q, world.state, world.released = q, state, released
        return world

    def _adopt(self, world: World, path: Path) -> None:
        """The robot's world from now on: kept on disk, and the warm run process's workers for its scene."""
        with self._lock:
            self.world, self.scene_file = world, path
        self._save_world()
        self.pool.warm(str(path), world.spec.name)

    def _save_world(self) -> None:
        with self._lock:
            w, scene = self.world, self.scene_file
        if w is not None and scene is not None:
            self.store.save_world({"scene": scene.relative_to(self.root).as_posix(), "q": [float(v) for v in w.q],
                                   "state": w.state.to_json(), "released": dict(w.released)})  # fmt: skip

    # -- paths -------------------------------------------------------------------------------
    def inside(self, rel: str, suffix: str) -> Path:
        """``rel`` under the root (symbolic links resolved), with that suffix; Conflict otherwise."""
        full, problem = under(rel, self.root, suffix)
        if full is None:
            raise Conflict(problem)
        return full

    def listing(self, suffix: str) -> list[str]:
        return sorted(
            str(p.relative_to(self.root)) for p in self.root.rglob(f"*{suffix}") if p.is_file() and p.resolve().is_relative_to(self.root)
        )

    # -- plan-task -------------------------------------------------------------------------------
    def plan_task(self, goal: str, path: str, out: str, relay: str = "auto") -> dict:
        """A goal (YAML text, as if it were the file at ``path``) planned into a script for ``out``
        (both relative to the root); GoalError (422) when it cannot be reached. ``relay``: as
        plan-task's --relay (how an object that must change sides gets there)."""
        from executor.load import robot_outside
        from executor.taskplan.goal import load_goal
        from executor.taskplan.script import plan_task

        full, script = self.inside(path, ".yaml"), self.inside(out, ".task")
        why = robot_outside(load_goal(full, goal, self.root).scene.robot, self.root)
        if why:
            raise Conflict(why)
        r = plan_task(full, script, text=goal, root=self.root, relay=relay)
        relays = [{"object": st.relay.obj, "how": st.relay.how, "from": st.relay.giver, "to": st.relay.receiver, "target": st.relay.target.label}
                  for st in r.plan.steps if st.relay is not None]  # fmt: skip
        return {"script": r.text, "path": out, "steps": len(r.predictions), "strategies": r.strategies(), "predicted_motion_s": r.predicted_s,
                "lower_bound_s": r.plan.lower_bound_s, "planning_s": r.timings["total_s"], "rounds": r.rounds, "relays": relays}  # fmt: skip

    # -- validation and submission ------------------------------------------------------------
    def validate(self, script: str, path: str, from_world: bool = False) -> Validation:
        """As `bimanual validate --json` (from the script's start), or from the current world as a run would."""
        full = self.inside(path, ".task")
        return validate(full, script, root=self.root, initial=self._initial_for(full, script, False) if from_world else None)

    def submit(self, script: str, path: str, seed: int = 1, strategy: str = "auto", reset: bool = False, sim: str = "kinematic") -> RunRecord:
        full = self.inside(path, ".task")
        v = validate(full, script, root=self.root, strategy=strategy, initial=self._initial_for(full, script, reset))
        if not v.valid:
            raise InvalidScript(v)
        with self._lock:
            rec = RunRecord(f"r{next(self._ids)}", script, full, seed, strategy, reset, steps=len(v.task.graph.steps) if v.task else 0, sim=sim)
            self.store.save_record(rec.id, rec.record())  # on disk before it is queued: a restart knows of it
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
            dropped = rec.state == "queued"
            if dropped:
                self._queue.remove(rec)
                rec.state = "cancelled"
                rec.push("end", {"state": "cancelled"})
        if dropped:
            self._retire(rec)
        return rec

    def get(self, run_id: str) -> RunRecord:
        rec = self.runs.get(run_id)
        if rec is None:
            raise KeyError(run_id)
        return rec

    def summary(self, rec: RunRecord) -> dict[str, Any]:
        """A run's state and, once it has ended, its report."""
        report = self.store.report(rec.id) if rec.stored else rec.report
        return rec.summary() | ({"report": report} if report is not None else {})

    def events(self, rec: RunRecord) -> list[dict]:
        """A run's events so far (from disk once it has ended)."""
        return self.store.events(rec.id) if rec.stored else rec.events

    def _retire(self, rec: RunRecord) -> None:
        """An ended run goes to disk and leaves memory (its events, frames, report and script)."""
        self.store.save_end(rec.id, rec.events, rec.report, self._live_trajectory(rec))
        self.store.save_record(rec.id, rec.record())
        rec.stored = True
        rec.events, rec.frames, rec.report, rec.header, rec.script, rec.stop = [], [], None, None, "", None

    # -- the world -----------------------------------------------------------------------------
    def reset(self, scene: str | None = None) -> dict:
        path = self.inside(scene, ".yaml") if scene else self.scene_file
        if path is None:
            raise Conflict("no scene to reset to: name one")
        if self.busy:
            raise Conflict("a run is executing: cancel it or wait before resetting the world")
        self._adopt(self._world_at(path), path)
        return self.world_json()

    def robot_of(self, scene) -> str:
        """The scene's robot, refused when its profile path leaves the root (as scenes and includes are)."""
        from executor.load import robot_outside

        why = robot_outside(scene.robot, self.root)
        if why:
            raise Conflict(f"scene {scene.name}: {why}")
        return scene.robot

    @property
    def robot(self) -> str | None:
        """The robot of the current world (None before the first run or reset)."""
        with self._lock:
            return self.world.spec.name if self.world is not None else None

    @property
    def busy(self) -> bool:
        return any(r.state == "running" for r in self.runs.values())

    def world_json(self) -> dict:
        with self._lock:
            w, scene = self.world, self.scene_file
        if w is None:
            return {"scene": None, "robot": None, "joints": {}, "objects": {}, "held": {}}
        snap = w.snapshot()
        objects = dict(snap.objects)
        kin = Kinematics.shared(w.spec)
        for side, att in snap.attachments.items():  # a held object is where its hand has it (20.12)
            objects[att.object] = Pose.from_se3(kin.tcp_pose(w.q, side) * att.tcp_T_object.to_se3())
        return {
            "scene": scene.relative_to(self.root).as_posix() if scene else None,
            "robot": w.spec.name,
            "joints": snap.joints,
            "objects": {k: v.to_json() for k, v in objects.items()},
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
            self.store.save_record(rec.id, rec.record())
            try:
                self._execute(rec)
            except Exception as exc:  # never lose the server to one run
                log.exception("run %s crashed", rec.id)
                rec.state = "failed"
                rec.report = rec.report or {"success": False, "notes": [f"internal error: {type(exc).__name__}: {exc}"], "steps": []}
            rec.push("end", {"state": rec.state})
            self._retire(rec)

    def _execute(self, rec: RunRecord) -> None:
        """Run ``rec`` in the warm run process (executor/serve/pool.py) and follow it."""
        initial = self._initial_for(rec.path, rec.script, rec.reset)  # no run changes the world meanwhile: runs go one by one
        start = (str(self.scene_file), initial.q.copy(), initial.state.copy(), dict(initial.released)) if initial is not None else None
        proc = self.pool.take()
        proc.cancel.clear()
        rec.stop = proc.cancel
        if rec.cancel.is_set():
            proc.cancel.set()
        spec = {"path": str(rec.path), "script": rec.script, "root": str(self.root), "seed": rec.seed, "strategy": rec.strategy,
                "initial": start, "sim": rec.sim}  # fmt: skip
        self._running[rec.id] = proc
        usable = False
        try:
            proc.conn.send(("run", spec))
            usable = self._follow(rec, proc)
        except (OSError, ValueError) as exc:  # the pipe broke as the run was handed over
            rec.state = "failed"
            rec.report = {"success": False, "steps": [], "notes": [f"the run process could not take the run: {exc}"]}
        finally:
            self._running.pop(rec.id, None)
            self.pool.give_back(proc, usable)

    def _follow(self, rec: RunRecord, proc) -> bool:
        """Follow the run's messages until it ends; False where the process died (it is replaced)."""
        conn = proc.conn
        while True:
            try:
                if not conn.poll(0.2):
                    if not proc.alive:
                        raise EOFError
                    continue
                msg = conn.recv()
            except (EOFError, OSError):
                rec.state = "failed"
                rec.report = {"success": False, "steps": [], "notes": [f"the run process died (exit code {proc.proc.exitcode})"]}
                return False
            if msg[0] == "crashed":
                rec.state = "failed"
                rec.report = {"success": False, "steps": [], "notes": [f"internal error in the run process: {msg[1]}"]}
                return False
            if msg[0] == "invalid":  # the world changed since it was queued
                rec.state = "failed"
                rec.report = {"success": False, "steps": [], "errors": msg[1]["errors"],
                              "notes": ["invalid in the world the runs before it left: nothing was planned"]}  # fmt: skip
                return True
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
                return True

    def _set_world(self, scene_file: Path, q, state, released) -> None:
        """The robot is where the run left it (a failed step left it as before that step)."""
        self._adopt(self._world_at(scene_file, q, state, released), scene_file)

    def trajectory(self, rec: RunRecord) -> dict | None:
        """The run's trajectory (so far, while it runs), in the viewer's format."""
        return self.store.trajectory(rec.id) if rec.stored else self._live_trajectory(rec)

    def _live_trajectory(self, rec: RunRecord) -> dict | None:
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
        self._thread.join(30)
        self.pool.close()

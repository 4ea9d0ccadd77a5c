"""The served robot's warm run process (issue 20.13): started ahead, reused, replaced when it dies.

:class:`RunPool` keeps one process of :func:`executor.serve.runproc.serve_runs` ready, with
planner workers for the scene the robot's world is in. A run takes it, uses it and gives it
back; a process that died (or that a run left unusable) is dropped and a new one is started
at once, in the background, so that the next run finds it warm. After
``RECYCLE_AFTER_RUNS`` runs a process is replaced all the same, which bounds whatever a
long life in one interpreter would gather.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import threading
from typing import Any

log = logging.getLogger(__name__)

RECYCLE_AFTER_RUNS = 100
READY_TIMEOUT_S = 120.0


class RunProcess:
    """One run process and its pipe; ``cancel`` is the event a run in it watches."""

    def __init__(self) -> None:
        from executor.serve import runproc

        ctx = mp.get_context("spawn")
        self.cancel = ctx.Event()
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(
            target=runproc.serve_runs, args=(child, self.cancel), name="bimanual-run"
        )  # not a daemon: it has its planner workers
        self.proc.start()
        child.close()
        self.runs = 0
        self.scene: tuple[str, str] | None = None  # (scene file, robot) its workers are for
        self.ready = False

    def wait_ready(self, timeout_s: float = READY_TIMEOUT_S) -> bool:
        if not self.ready:
            try:
                self.ready = self.conn.poll(timeout_s) and self.conn.recv()[0] == "ready"
            except (EOFError, OSError):
                self.ready = False
        return self.ready

    def prepare(self, scene_file: str, robot: str) -> bool:
        """Start its planner workers for a scene (a no-op for the scene it has); False if it died."""
        if self.scene == (scene_file, robot):
            return True
        try:
            self.conn.send(("prepare", scene_file, robot))
            ok = self.conn.poll(READY_TIMEOUT_S) and self.conn.recv()[0] == "prepared"
        except (EOFError, OSError):
            ok = False
        if ok:
            self.scene = (scene_file, robot)
        return ok

    @property
    def alive(self) -> bool:
        return self.proc.is_alive()

    def close(self) -> None:
        try:
            if self.proc.is_alive():
                self.conn.send(("quit",))
                self.proc.join(10)
        except (OSError, ValueError):
            pass
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(5)
        self.conn.close()


class RunPool:
    """One warm :class:`RunProcess`, for the scene the robot's world is in."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._ready: RunProcess | None = None  # the process a run takes next
        self._busy: RunProcess | None = None  # the process a run is using
        self._scene: tuple[str, str] | None = None  # (scene file, robot) the next run will most likely need
        self._warming: threading.Thread | None = None
        self._closed = False
        self.started = 0  # processes started (a test and `bench serve` read it)

    def warm(self, scene_file: str | None = None, robot: str | None = None) -> None:
        """Have a process ready (in the background), with workers for this scene when given.
        While a run uses the process, it is prepared when the run gives it back."""
        with self._lock:
            if scene_file is not None and robot is not None:
                self._scene = (scene_file, robot)
            if self._closed or self._busy is not None or (self._warming is not None and self._warming.is_alive()):
                return
            self._warming = threading.Thread(target=self._prepare, name="bimanual-warm", daemon=True)
            self._warming.start()

    def _prepare(self) -> None:
        with self._lock:
            proc, scene = self._ready, self._scene
        if proc is None or not proc.alive:
            proc = RunProcess()
            with self._lock:
                self.started += 1
        ok = proc.wait_ready() and (scene is None or proc.prepare(*scene))
        with self._lock:
            keep = ok and not self._closed
            self._ready = proc if keep else None
        if not keep:
            proc.close()

    def take(self) -> RunProcess:
        """The warm process (waiting for one being started); a new one where there is none."""
        warming = self._warming
        if warming is not None:
            warming.join()
        with self._lock:
            proc, self._ready = self._ready, None
        if proc is None or not proc.alive:
            proc = RunProcess()
            with self._lock:
                self.started += 1
            if not proc.wait_ready():
                log.warning("a run process did not start")
        with self._lock:
            self._busy = proc
        return proc

    def give_back(self, proc: RunProcess, usable: bool) -> None:
        """After a run: keep the process for the next one, or replace it (died, unusable, old)."""
        proc.runs += 1
        keep = usable and proc.alive and proc.runs < RECYCLE_AFTER_RUNS and not self._closed
        with self._lock:
            self._busy = None
            if keep:
                self._ready = proc
        if not keep:
            proc.close()
        self.warm()

    def close(self) -> None:
        with self._lock:
            self._closed = True
            proc, self._ready = self._ready, None
            warming = self._warming
        if warming is not None:
            warming.join(READY_TIMEOUT_S)
        if proc is not None:
            proc.close()

    def info(self) -> dict[str, Any]:
        with self._lock:
            return {"ready": self._ready is not None, "started": self.started}

"""Planner worker processes: one per arm, each with its own world model (thesis 5.1.3).

A worker loads the robot and the scene once, says :class:`Ready`, then serves typed
messages over a pipe:

* :class:`Sync` -- replace its world (joint values, object poses, attachments) with the
  master's; the manager does this before every planning phase (answer: :class:`Synced`);
* :class:`Plan` -- plan in its own world: the request's start and state are taken from the
  world it was last synchronised to (answer: :class:`Result`);
* :class:`StateQuery` -- return its world (tests compare the two worlds; answer: :class:`State`);
* :class:`Quit` (answer: :class:`Bye`); :class:`Sleep`, for fault tests (a worker that hangs).

The manager side, :class:`WorkerHandle`, notices a worker that died or does not answer
within the deadline, restarts it, and lets the caller re-plan once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import multiprocessing as mp
import os
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planners.request import PlanRequest, PlanResult, PlanStatus
from robots.spec import DEFAULT_ROBOT
from robots.world import WorldState

log = logging.getLogger(__name__)


# -- the messages (manager -> worker, and the answers) -------------------------------------
@dataclass(frozen=True)
class Sync:
    state: WorldState


@dataclass(frozen=True)
class Plan:
    request: PlanRequest


@dataclass(frozen=True)
class StateQuery:
    pass


@dataclass(frozen=True)
class Quit:
    pass


@dataclass(frozen=True)
class Sleep:
    seconds: float


@dataclass(frozen=True)
class Ready:
    pid: int


@dataclass(frozen=True)
class Synced:
    pass


@dataclass(frozen=True)
class State:
    state: WorldState | None


@dataclass(frozen=True)
class Result:
    result: PlanResult
    elapsed_s: float
    started: float


@dataclass(frozen=True)
class Bye:
    pass


@dataclass(frozen=True)
class Slept:
    pass


# A worker's start loads the robot, the scene and -- with a cold cache, on a loaded machine, for
# minutes -- compiles the kernels: it counts as hung only once it has used no CPU for
# STARTUP_IDLE_S (read from /proc; a fixed STARTUP_TIMEOUT_S where there is none), and at most
# STARTUP_LIMIT_S in all. (A fixed 120 s made two benchmarks that started at once on a cold cache
# restart their workers, which then compiled again from the start.)
STARTUP_TIMEOUT_S = 120.0
STARTUP_IDLE_S = 20.0
STARTUP_LIMIT_S = 900.0
GRACE_S = 2.0  # beyond a request's deadline before a worker counts as hung


@contextlib.contextmanager
def _sigint_ignored():
    """SIGINT ignored while a worker is spawned; Python keeps an inherited SIG_IGN for SIGINT."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _serve(conn, scene_path: str, robot: str, verbose: bool, collision: str = "fast") -> None:
    # The terminal sends Ctrl-C to the whole process group: the manager decides what it
    # means (stop, write the report) and ends the workers; they never print a traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ["BIMANUAL_VERBOSE"] = "1" if verbose else "0"
    import numpy as np

    from planners.motion import MotionPlanner
    from robots.scene import load_scene
    from robots.spec import load_robot

    spec = load_robot(robot)
    scene = load_scene(scene_path)
    planner = MotionPlanner(spec, scene)
    planner.warm_up(collision)  # the compiled kernels loaded now, not in the first plan
    world: WorldState | None = None
    conn.send(Ready(os.getpid()))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if isinstance(msg, Quit):
            conn.send(Bye())
            return
        if isinstance(msg, Sync):
            world = msg.state.copy()
            conn.send(Synced())
        elif isinstance(msg, StateQuery):
            conn.send(State(world))
        elif isinstance(msg, Plan):
            req: PlanRequest = msg.request
            if world is not None:
                start = np.array([world.joints[j] for j in spec.joint_names])
                req = dataclasses.replace(req, start=start, state=world)
            t0 = time.perf_counter()
            try:
                result = planner.plan(req)
            except Exception as exc:  # a bad request must not kill the worker
                result = PlanResult(PlanStatus.FAILED, req.groups, message=f"planner error: {exc}")
            conn.send(Result(result, time.perf_counter() - t0, t0))
        elif isinstance(msg, Sleep):
            time.sleep(msg.seconds)
            conn.send(Slept())


@dataclass
class PlanAnswer:
    result: PlanResult
    elapsed_s: float  # inside the worker
    started: float  # perf_counter in the worker when planning began (same clock on Linux)
    restarted: bool = False


def _cpu_s(pid: int) -> float | None:
    """The CPU time [s] process ``pid`` has used (user + system; Linux's /proc), None where unknown."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


class WorkerError(RuntimeError):
    """A worker died or hung, and restarting it did not help; the message says what happened."""


MAX_ATTEMPTS = 3  # per call: the first try and two restarts


class WorkerHandle:
    """The manager's end of one worker process.

    A worker may die at any moment (start-up, idle, sync, mid-plan, while answering):
    every call notices it, restarts the worker, re-synchronises it to the world it was
    last given and repeats the call (a plan with the same request and seed, so the
    same path). Only a worker that fails :data:`MAX_ATTEMPTS` times in a row is an error.
    """

    def __init__(
        self, name: str, scene_path: str, robot: str = DEFAULT_ROBOT, verbose: bool = False, *, start: bool = True, collision: str = "fast"
    ) -> None:
        self.name, self.scene_path, self.robot, self.verbose = name, scene_path, robot, verbose
        self.collision = collision  # "fast": the worker loads the compiled collision core when it starts
        self._ctx = mp.get_context("spawn")
        self.proc: Any = None
        self.conn: Any = None
        self.restarts = 0
        self.synced: WorldState | None = None  # the world it was last synchronised to
        if start:
            self.start()

    @staticmethod
    def start_all(handles: list[WorkerHandle]) -> None:
        """Start several workers at once (each loads the robot and scene in its own process)."""
        for h in handles:
            h._launch()
        for h in handles:
            try:
                h._await_ready()
            except WorkerError as exc:
                log.warning("%s; starting it again", exc)
                h.kill()
                h.restarts += 1
                h.start()

    # -- process -----------------------------------------------------------------------
    def _spawn(self) -> None:
        self._launch()
        self._await_ready()

    def _launch(self) -> None:
        parent, child = self._ctx.Pipe()
        self.proc = self._ctx.Process(
            target=_serve, args=(child, self.scene_path, self.robot, self.verbose, self.collision), name=f"planner-{self.name}", daemon=True
        )
        with _sigint_ignored():  # inherited through exec: Ctrl-C (sent to the whole group) is the manager's alone
            self.proc.start()
        child.close()
        self.conn = parent

    def _await_ready(self) -> None:
        try:
            self._await_start()
            msg = self.conn.recv()
        except (EOFError, OSError) as exc:
            raise WorkerError(f"planner worker {self.name} died while starting ({type(exc).__name__})") from None
        if not isinstance(msg, Ready):
            raise WorkerError(f"planner worker {self.name} failed to start: {msg}")

    def _await_start(self) -> None:
        """Until the worker's first message: WorkerError once it has worked on nothing (no CPU
        time) for STARTUP_IDLE_S, or STARTUP_LIMIT_S have gone by."""
        t0 = busy_at = time.monotonic()
        used = _cpu_s(self.proc.pid)
        while not self.conn.poll(1.0):
            now = time.monotonic()
            if used is None:  # no /proc: the fixed limit
                if now - t0 > STARTUP_TIMEOUT_S:
                    raise WorkerError(f"planner worker {self.name} did not start within {STARTUP_TIMEOUT_S:.0f} s")
                continue
            if (cpu := _cpu_s(self.proc.pid)) is not None and cpu > used:
                used, busy_at = cpu, now
            if now - busy_at > STARTUP_IDLE_S:
                raise WorkerError(f"planner worker {self.name} did not start: it used no CPU for {STARTUP_IDLE_S:.0f} s ({now - t0:.0f} s after it was started)")
            if now - t0 > STARTUP_LIMIT_S:
                raise WorkerError(f"planner worker {self.name} did not start within {STARTUP_LIMIT_S:.0f} s")

    def start(self) -> None:
        """Start the process (and re-synchronise it); retried up to MAX_ATTEMPTS times."""
        for attempt in range(MAX_ATTEMPTS):
            try:
                self._spawn()
                if self.synced is not None:
                    self._call(Sync(self.synced), 30.0)
                return
            except WorkerError as exc:
                self.kill()
                if attempt == MAX_ATTEMPTS - 1:
                    raise WorkerError(f"{exc}; it could not be started in {MAX_ATTEMPTS} attempts") from None
                log.warning("%s; starting it again", exc)
                self.restarts += 1

    @property
    def pid(self) -> int:
        return self.proc.pid

    def kill(self) -> None:
        if self.proc is not None and self.proc.is_alive():
            self.proc.kill()
            self.proc.join(5)
        if self.conn is not None:
            self.conn.close()

    def restart(self) -> None:
        self.kill()
        self.restarts += 1
        self.start()

    # -- calls -------------------------------------------------------------------------
    def _call(self, msg, timeout_s: float):
        try:
            self.conn.send(msg)
            if not self.conn.poll(timeout_s):
                raise WorkerError(f"planner worker {self.name} did not answer within {timeout_s:.1f} s")
            return self.conn.recv()
        except (EOFError, BrokenPipeError, ConnectionResetError, OSError) as exc:
            raise WorkerError(f"planner worker {self.name} died ({type(exc).__name__})") from None

    def _recovering(self, what: str, call):
        """``call()``, restarting the worker (re-synchronised) after each failure."""
        for attempt in range(MAX_ATTEMPTS):
            try:
                return call()
            except WorkerError as exc:
                if attempt == MAX_ATTEMPTS - 1:
                    raise WorkerError(f"{exc} during {what}; restarted {attempt} times, it failed every time") from None
                log.warning("%s during %s; restarting it", exc, what)
                self.restart()
        raise AssertionError("unreachable")  # pragma: no cover

    def sync(self, state: WorldState, timeout_s: float = 30.0) -> None:
        self.synced = state.copy()
        self._recovering("sync", lambda: self._call(Sync(state), timeout_s))

    def state(self, timeout_s: float = 30.0) -> WorldState:
        return self._recovering("a state query", lambda: self._call(StateQuery(), timeout_s)).state

    def send_plan(self, req: PlanRequest) -> None:
        """Start planning (non-blocking); collect with :meth:`receive`."""

        def send() -> None:
            try:
                self.conn.send(Plan(req))
            except (BrokenPipeError, ConnectionResetError, OSError) as exc:
                raise WorkerError(f"planner worker {self.name} died ({type(exc).__name__})") from None

        self._recovering("sending a plan request", send)

    def receive(self, deadline_s: float) -> PlanAnswer:
        """The answer to the last plan request; WorkerError if the worker died or hung meanwhile."""
        t_end = time.perf_counter() + deadline_s + GRACE_S
        while True:
            left = t_end - time.perf_counter()
            if left <= 0:
                raise WorkerError(f"planner worker {self.name} hung (no answer {deadline_s + GRACE_S:.1f} s after the request)")
            try:
                ready = self.conn.poll(min(left, 0.2))
                msg = self.conn.recv() if ready else None
            except (EOFError, OSError) as exc:
                raise WorkerError(f"planner worker {self.name} died ({type(exc).__name__})") from None
            if msg is not None:
                if not isinstance(msg, Result):
                    raise WorkerError(f"planner worker {self.name} answered {type(msg).__name__} to a plan request")
                return PlanAnswer(msg.result, msg.elapsed_s, msg.started)
            if not self.proc.is_alive():
                raise WorkerError(f"planner worker {self.name} died (exit code {self.proc.exitcode})")

    def stop(self) -> None:
        try:
            if self.proc is not None and self.proc.is_alive():
                self._call(Quit(), 5.0)
        except WorkerError:
            pass
        self.kill()


def plan_with_retry(worker: WorkerHandle, state: WorldState, req: PlanRequest) -> PlanAnswer:
    """Plan on one worker; if it dies or hangs, restart it in ``state`` and re-plan (same request, same seed)."""
    failures: list[str] = []
    for attempt in range(MAX_ATTEMPTS):
        try:
            worker.send_plan(req)
            ans = worker.receive(req.deadline_s)
        except WorkerError as exc:
            failures.append(str(exc))
            if attempt == MAX_ATTEMPTS - 1:
                raise WorkerError(f"{exc}; restarted and re-planned {attempt} times, it failed every time") from None
            log.warning("%s; restarting it and planning again", exc)
            worker.synced = state.copy()
            worker.restart()
            continue
        if failures:
            ans.restarted = True
            note = f"re-planned after: {'; '.join(failures)}"
            ans.result.message = f"{ans.result.message}; {note}" if ans.result.message else note
        return ans
    raise AssertionError("unreachable")  # pragma: no cover

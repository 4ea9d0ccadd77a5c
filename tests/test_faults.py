"""Fault injection (issue 10.17): a planner worker SIGKILLed at any moment never costs the run.

Start-up, idle between steps, sync, mid-plan, answering: the worker is restarted,
re-synchronised and asked again, and the run gives the same steps and paths as
without the fault (same seeds). The report counts the restarts.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import random
import signal
import threading
import time
from pathlib import Path

import pytest

from executor.load import load_task
from executor.runner import Runner
from executor.settings import RunSettings
from executor.worker import WorkerError, WorkerHandle

ROOT = Path(__file__).resolve().parent.parent
RUNS = 12  # kills from start-up to the end of the run (20 took 56 s of the suite; 12 land as many kinds)


def _key(report):
    return [(s.op, s.strategy, round(s.path_length_rad, 9), s.status) for s in report.steps]


class _Killer(threading.Thread):
    """SIGKILLs the named worker process ``delay`` s after it first appears (or at once)."""

    def __init__(self, name: str, delay: float) -> None:
        super().__init__(daemon=True)
        self.name_, self.delay, self.killed, self.stop = name, delay, False, threading.Event()

    def run(self) -> None:
        t_seen = None
        while not self.stop.is_set():
            procs = [p for p in mp.active_children() if p.name == self.name_ and p.is_alive()]
            if procs and t_seen is None:
                t_seen = time.perf_counter()
            if procs and time.perf_counter() - t_seen >= self.delay:
                try:
                    os.kill(procs[0].pid, signal.SIGKILL)
                    self.killed = True
                except ProcessLookupError:
                    continue
                return
            time.sleep(0.002)


@pytest.mark.slow
def test_worker_killed_at_random_moments():
    task = load_task(ROOT / "tasks" / "crossing.task")
    baseline = Runner(task, RunSettings(seed=1)).run()
    assert baseline.success
    t_run = baseline.wall_s
    rng = random.Random(0)
    killed = 0
    for run in range(RUNS):
        # from the first moments of start-up to the end of the run
        delay = 0.0 if run < 2 else rng.uniform(0.0, 0.9 * t_run)
        killer = _Killer(f"planner-{rng.choice(['left', 'right'])}", delay)
        killer.start()
        report = Runner(task, RunSettings(seed=1)).run()
        killer.stop.set()
        killer.join()
        assert report.success, (run, delay, [s.message for s in report.steps], report.notes)
        assert _key(report) == _key(baseline), (run, delay)
        # a worker killed after its last use (the final step plans on the other one, or the
        # workers are being stopped) costs nothing and is never restarted
        killed += killer.killed and report.totals()["worker_restarts"] >= 1
    assert killed >= RUNS // 2  # most kills landed while the worker was still needed, and were counted


def test_worker_killed_while_idle_is_restarted_on_sync(spec, scenes):
    scene = scenes["crossing"]
    w = WorkerHandle("right", scene.file)
    try:
        state = scene.initial_state(dict(zip(spec.joint_names, spec.configuration("crossing_5_5"), strict=True)))
        w.sync(state)
        pid = w.pid
        os.kill(pid, signal.SIGKILL)
        time.sleep(0.2)
        w.sync(state)  # the dead worker is noticed, restarted, synchronised
        assert w.restarts == 1 and w.pid != pid
        assert w.state() == state  # and it holds the world it was given
    finally:
        w.stop()


def test_a_worker_that_never_starts_is_one_clear_error(tmp_path):
    w = WorkerHandle("left", str(tmp_path / "missing.yaml"), start=False)
    with pytest.raises(WorkerError, match="could not be started in 3 attempts"):
        w.start()


def test_a_slow_start_that_works_is_waited_for_and_a_stopped_one_is_restarted(spec, scenes, monkeypatch):
    """A start counts as hung only once the worker uses no CPU (a cold cache compiles for minutes
    on a loaded machine; a fixed 120 s limit restarted such workers, which compiled again). Here
    with the limits shrunk: a real worker whose start (loading the robot and the scene, ~1-3 s of
    CPU) outlasts the 0.5 s fixed limit is not restarted; one stopped (SIGSTOP) as it starts
    is, after the idle limit."""
    import executor.worker as W

    monkeypatch.setattr(W, "STARTUP_IDLE_S", 2.0)
    monkeypatch.setattr(W, "STARTUP_TIMEOUT_S", 0.5)  # (the fixed limit, used only without /proc)
    scene = scenes["crossing"]
    busy = WorkerHandle("left", scene.file)
    try:
        assert busy.restarts == 0
    finally:
        busy.stop()
    stopped = WorkerHandle("right", scene.file, start=False)
    stopped._launch()
    os.kill(stopped.proc.pid, signal.SIGSTOP)
    with pytest.raises(WorkerError, match="used no CPU for 2 s"):
        stopped._await_start()
    stopped.kill()

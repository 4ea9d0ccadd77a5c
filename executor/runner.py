"""Run a task: every step planned by its strategy (executor/strategies/), executed on a
simulator, reported.

The runner orders the steps, keeps the planner workers and asks the simulator; it knows no
strategy. Per step it computes the arms' goals (those validation chose first, so the world
runs as it was validated), asks :func:`executor.strategies.plan_step` for the step's actions
(motions and effects, nothing executed yet) and performs them: each motion on the simulator,
each effect on the master world. With plan-ahead (thesis 7.1) the next step is planned, from
the world these actions will leave, while they execute.

The master world is changed only by motions that ran clean in the simulator; a step that
fails leaves it as it was before the step.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from collections.abc import Callable

from dsl.graph import Step
from executor.ahead import PlanAhead, plan_ahead
from executor.classify import Strategy
from executor.errors import Cancelled, StepFailed
from executor.goals import ArmGoal
from executor.load import LoadedTask
from executor.predict import StepPrediction, predict
from executor.report import RunReport, StepReport, merge_physics
from executor.settings import RunSettings
from executor.simulator import KinematicSimulator, Simulator
from executor.strategies import Action, Effect, Move, apply_action, plan_step
from executor.strategies.context import StepContext
from executor.worker import WorkerError, WorkerHandle
from executor.world import World, hand_motions, touch_at_start
from planners.trajectory import Trajectory

log = logging.getLogger(__name__)

class Runner:
    def __init__(
        self,
        task: LoadedTask,
        settings: RunSettings,
        on_step: Callable[[StepReport], None] | None = None,
        predictions: list[StepPrediction] | None = None,
        *,
        initial: World | None = None,
        cancel: threading.Event | None = None,
        on_event: Callable[[str, dict], None] | None = None,
        workers: dict[str, WorkerHandle] | None = None,
        simulator: Simulator | None = None,
    ) -> None:
        """``predictions``: validate's (executor.predict) for this task and strategy setting;
        computed here when not given. Their decisions are the strategies the steps run with.
        ``initial``: the world to start from (a served robot's), else the script's start.
        ``cancel``: set it to stop the run before its next motion (the world stays as the last
        clean motion left it). ``on_event(kind, data)``: step events, for a live view.
        ``workers``: planner workers already running for this scene and robot (a served robot's
        warm pool): used and left running, their early answers drained at the end.
        ``simulator``: where motions run (default: the kinematic simulator)."""
        self.task, self.settings = task, settings
        self.cancel, self.on_event, self.on_step = cancel, on_event, on_step
        self.spec, self.scene = task.spec, task.scene
        if predictions is None:
            forced = None if settings.strategy == "auto" else Strategy(settings.strategy)
            predictions, _ = predict(task.graph, task.spec, task.scene, forced=forced, initial=initial)
        self.world = World(self.spec, self.scene, self.spec.configuration(task.graph.start or self.scene.start))
        if initial is not None:
            self.world.q, self.world.state, self.world.released = initial.q.copy(), initial.state.copy(), dict(initial.released)
        else:
            touch_at_start(self.world)  # a start resting fingers on an object may leave it (20.3)
        self.workers: dict[str, WorkerHandle] = dict(workers) if workers else {}
        self._borrowed = bool(workers)
        self._restarts0 = {s: w.restarts for s, w in self.workers.items()}
        self.ahead = PlanAhead(self.workers)  # every sync and plan goes through it (plan-ahead)
        self.ctx = StepContext(task, settings.planning(), predictions, self.ahead, self.world)
        self.sim = simulator or KinematicSimulator(settings.resolution_rad, settings.record)
        self.frames: list[dict] = []
        self.motions: list[tuple[int, Trajectory]] = []  # (step index, executed trajectory), with keep_motions
        self.clock = 0.0  # simulated time [s]
        self.report = RunReport(str(task.path), settings.seed, settings.strategy, settings.planner, timing=settings.timing)

    # -- workers -----------------------------------------------------------------------
    def start_workers(self) -> None:
        if self._borrowed:
            return
        for side in ("left", "right"):
            self.workers[side] = WorkerHandle(side, self.scene.file, self.spec.name, self.settings.verbose, start=False,
                                              collision=self.settings.collision)  # fmt: skip
        WorkerHandle.start_all(list(self.workers.values()))

    def stop_workers(self) -> None:
        if self._borrowed:  # they serve the next run: nothing of this one may stay in their pipes
            self.ahead.drain()
            return
        for w in self.workers.values():
            w.stop()

    # -- the run -----------------------------------------------------------------------------
    def run(self) -> RunReport:
        t0 = time.perf_counter()
        self.report.notes.append(self.ctx.regions.describe())
        try:
            self.start_workers()
            note = self.sim.start(self.world)  # physics: the world settles, empty hands open (a grasp closes from open)
            if note:
                self.report.notes.append(note)
            for step in self.task.graph.steps:
                if self.cancel is not None and self.cancel.is_set():
                    self.report.cancelled = True
                    self.report.notes.append(f"cancelled before step {step.index}: the world is as step {step.index - 1} left it")
                    break
                self._emit("step", {"index": step.index, "line": step.span.line, "op": step.describe(), "t_s": self.clock})
                rep = self.run_step(step)
                self.report.steps.append(rep)
                if self.on_step:
                    self.on_step(rep)
                self._emit(
                    {"ok": "done", "cancelled": "cancelled"}.get(rep.status, "failed"), {**dataclasses.asdict(rep), "t_s": self.clock}
                )
                if rep.status == "cancelled":
                    self.report.cancelled = True
                    self.report.notes.append(f"cancelled during step {step.index}: {rep.message}")
                if rep.status != "ok":
                    break
            self.report.success = len(self.report.steps) == len(self.task.graph.steps) and all(s.status == "ok" for s in self.report.steps)
        except WorkerError as exc:  # a worker that cannot be started at all
            self.report.success = False
            self.report.notes.append(f"run stopped: {exc}")
        except KeyboardInterrupt:
            self.report.interrupted = True
            raise
        finally:
            self.report.wall_s = time.perf_counter() - t0
            self.report.physics = self.sim.finish(self.world)
            self.stop_workers()
        return self.report

    def _emit(self, kind: str, data: dict) -> None:
        if self.on_event is not None:
            self.on_event(kind, data)

    def run_step(self, step: Step) -> StepReport:
        """Plan and execute one step: to the goal configurations validation chose first; if those
        cannot be planned, to the next goal set (``StepContext.goals``), last to any goal (the
        report says so). A failure is reported, not raised."""
        saved = self.ahead.saved_s
        before = (self.world.q.copy(), self.world.state.copy(), dict(self.world.released))
        tries = self.ctx.goals(step, self.world)
        notes: list[str] = []
        for k, (what, goals) in enumerate(tries):
            rep = self._dispatch(step, goals, before, reraise=k < len(tries) - 1)
            if rep.status != "retry":
                break
            notes.append(f"the goal configurations {what} could not be reached ({rep.message}); planned to {tries[k + 1][0]} instead")
        rep.message = "; ".join(m for m in (*notes, rep.message) if m)
        rep.worker_restarts = sum(w.restarts - self._restarts0.get(s, 0) for s, w in self.workers.items())
        rep.plan_ahead_saved_s = self.ahead.saved_s - saved
        return rep

    def _dispatch(self, step: Step, goals: dict[str, ArmGoal], before, *, reraise: bool = False) -> StepReport:
        """Plan and perform one step; a failure restores the world (``reraise``: a "retry" report)."""
        rep = StepReport(step.index, step.span.line, step.describe(), [o.arm for o in step.ops], "", "", file=step.span.file)
        rep.t_start_s = self.clock
        frames, motions, clock = len(self.frames), len(self.motions), self.clock
        try:
            self.perform(step, plan_step(self.ctx, step, goals, rep), rep)
            rep.status = "ok"
            rep.holds = {side: a.object for side, a in sorted(self.world.state.attachments.items())}
        except (StepFailed, WorkerError) as exc:
            # on a simulator whose motions cannot be undone (physics), a failure after one ran is physical
            physical = getattr(exc, "physical", False) or (getattr(self.sim, "irreversible", False) and self.clock > clock)
            if not physical:  # a physical failure happened: the world stays as physics measured it
                del self.frames[frames:], self.motions[motions:]
                self.clock = clock
                self.world.q, self.world.state, self.world.released = before[0].copy(), before[1].copy(), dict(before[2])
            if reraise and isinstance(exc, StepFailed) and not physical:
                rep.status = "retry"
                rep.message = str(exc)
            else:
                rep.status, rep.collisions = "failed", getattr(exc, "collisions", [])
                rep.message = f"{rep.message}; {exc}" if rep.message else str(exc)
        except Cancelled:
            rep.status = "cancelled"
            rep.message = "cancelled before its next motion: the world is as the last clean motion left it"
        rep.t_end_s = self.clock
        return rep

    # -- execution -----------------------------------------------------------------------------
    def perform(self, step: Step, actions: list[Action], rep: StepReport) -> None:
        """Run a planned step's actions in order (with plan-ahead, the next step is planned first)."""
        if self.settings.plan_ahead:
            plan_ahead(self.ctx, step, actions)
        for act in actions:
            if isinstance(act, Move):
                self._exec(act.trajectory, act.allowed, rep)
                continue
            before = self.world.q.copy()
            problem = apply_action(self.ctx, self.world, act)
            if self.settings.keep_motions and not problem:  # the hands' motions, for the export (issue 20.15)
                self.motions.extend((rep.index, t) for t in hand_motions(self.spec, before, self.world.q))
            if isinstance(act, Effect) and act.label == "transfer":
                rep.transfer_t_s = self.clock
            if problem:  # an open that would drop what the hand holds (validation says so too)
                raise StepFailed(problem)
            ex = self.sim.effect(self.world, before, act, self.clock)  # a physical hand follows
            if ex is not None:
                self._took(ex, rep)
                if not ex.ok:
                    raise StepFailed("; ".join(ex.problems), physical=True)

    def _exec(self, traj: Trajectory, allowed, rep: StepReport) -> None:
        if self.cancel is not None and self.cancel.is_set():
            raise Cancelled()
        if rep.execution_s == 0.0:  # the step's planning is done: say so once, before its first motion
            self._emit("planned", {"index": rep.index, "strategy": rep.strategy, "reason": rep.reason,
                                   "planning_s": rep.planning_s, "planning_s_by_arm": dict(rep.planning_s_by_arm), "t_s": self.clock})  # fmt: skip
            self._emit("executing", {"index": rep.index, "duration_s": traj.duration, "t_s": self.clock})
        t0 = time.perf_counter()
        ex = self.sim.execute(self.world, traj, allowed, self.clock)
        if self.settings.realtime and ex.ok:  # the motion takes as long as it would on the robot
            pause = ex.duration_s - (time.perf_counter() - t0)
            if pause > 0:
                (self.cancel.wait if self.cancel is not None else time.sleep)(pause)
        if not ex.ok:
            if ex.physics is not None:  # it happened on the (simulated) robot: say what physics saw
                self._took(ex, rep)
                raise StepFailed("; ".join(ex.problems), physical=True)
            collided = f"collision at t = {ex.duration_s:.3f} s: " + ", ".join(f"{c['a']} <-> {c['b']}" for c in ex.collisions)
            raise StepFailed("; ".join(ex.problems) if ex.problems else collided, ex.collisions)
        if ex.chain_error is not None:  # both hands on one object: what the simulator measured
            rep.chain_error_mm = max(rep.chain_error_mm or 0.0, ex.chain_error[0] * 1000.0)
            rep.chain_error_deg = max(rep.chain_error_deg or 0.0, math.degrees(ex.chain_error[1]))
        rep.execution_s += ex.duration_s
        self._took(ex, rep)
        if self.settings.keep_motions:
            self.motions.append((rep.index, traj))

    def _took(self, ex, rep: StepReport) -> None:
        """A motion's or a physical hand action's time, frames and measurements."""
        if ex.physics is not None:
            rep.physics = merge_physics(rep.physics, ex.physics)
        self.clock += ex.duration_s
        self.frames.extend(ex.frames)

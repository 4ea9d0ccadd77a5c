"""Run a task: classify every step, plan it in the workers' worlds, execute it, report it.

Dispatch per strategy (thesis 5.1-5.3):

* **parallel** -- both workers are synchronised from the master, each plans its arm
  with the virtual wall in its own world at the same time; the two trajectories are
  merged into one 14-DOF motion and executed on the master.
* **joint** -- one 14-DOF plan without the wall; if it fails within its deadline the
  step escalates to sequential and the report says why.
* **sequential** -- the arm with the shorter reach goes first (rule stated in
  ``_order``). Its goal configuration and its retreat out of the shared band are fixed
  before planning; the second arm's world gets the first arm at its retreat and the
  first arm's object moved *virtually* to where it will be (fig. 5.8). Both arms plan
  at the same time, in their own processes; execution is one after the other.

The master world is changed only by motions that ran clean in the simulator.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from collections.abc import Callable

import numpy as np

from dsl.graph import Op, OpKind, Step
from executor.ahead import PlanAhead, Recorded
from executor.classify import Decision, Strategy
from executor.coupled import CoupledPlanner, run_coupled
from executor.errors import Cancelled, StepFailed
from executor.goals import ArmGoal, arm_goal
from executor.load import LoadedTask
from executor.predict import IK_CANDIDATES, CheckerCache, StepPrediction, coupled_decision, decide, predict, solve_goal
from executor.regions import regions_for
from executor.report import RunReport, StepReport
from executor.sequential import run_sequential
from executor.simulator import execute
from executor.worker import PlanAnswer, WorkerError, WorkerHandle
from executor.world import World, apply_op, touch_at_start
from planners.request import JointGoal, PlanRequest, PlanResult, PoseGoal
from planners.trajectory import Trajectory
from robots.collision import CollisionChecker
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.world import Pose

log = logging.getLogger(__name__)

DEFAULT_DEADLINE_S = 5.0


@dataclasses.dataclass(frozen=True)
class RunSettings:
    seed: int = 1
    strategy: str = "auto"  # auto | parallel | joint | sequential
    planner: str = "RRTConnect"
    deadline_s: float = DEFAULT_DEADLINE_S
    resolution_rad: float = math.radians(1.0)
    record: bool = False
    verbose: bool = False
    plan_ahead: bool = False  # thesis 7.1: plan the next step while this one executes
    realtime: bool = False  # execute at the robot's speed (wall-clock paced), as the real robot would
    keep_motions: bool = False  # keep every executed trajectory (Runner.motions), e.g. to export them
    timing: str = "continuous"  # continuous (corners blended) | segments (rest to rest on every piece)
    collision: str = "fast"  # fast | coal: the planners' collision back-end (the simulator re-checks with coal)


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
    ) -> None:
        """``predictions``: validate's (executor.predict) for this task and strategy setting;
        computed here when not given. Their decisions are the strategies the steps run with.
        ``initial``: the world to start from (a served robot's), else the script's start.
        ``cancel``: set it to stop the run before its next motion (the world stays as the last
        clean motion left it). ``on_event(kind, data)``: step events, for a live view.
        ``workers``: planner workers already running for this scene and robot (a served robot's
        warm pool): used and left running, their early answers drained at the end."""
        self.task, self.settings = task, settings
        self.cancel, self.on_event = cancel, on_event
        if predictions is None:
            forced = None if settings.strategy == "auto" else Strategy(settings.strategy)
            predictions, _ = predict(task.graph, task.spec, task.scene, forced=forced, initial=initial)
        self._planned: dict[int, Decision] = {p.step.index: p.decision for p in predictions if p.step.two_arm}
        self._predictions: dict[int, StepPrediction] = {p.step.index: p for p in predictions}
        self.spec, self.scene = task.spec, task.scene
        self.kin = Kinematics(self.spec)
        self.regions = regions_for(self.spec, self.scene)
        self.ik = {s: IKSolver(self.spec, s) for s in self.spec.arms}
        self.start_q = self.spec.configuration(task.graph.start or self.scene.start)
        self.world = World(self.spec, self.scene, self.start_q)
        if initial is not None:
            self.world.q, self.world.state, self.world.released = initial.q.copy(), initial.state.copy(), dict(initial.released)
        else:
            touch_at_start(self.world)  # a start resting fingers on an object may leave it (20.3)
        self.workers: dict[str, WorkerHandle] = dict(workers) if workers else {}
        self._borrowed = bool(workers)
        self._restarts0 = {s: w.restarts for s, w in self.workers.items()}
        self.on_step = on_step
        self.frames: list[dict] = []
        self.motions: list[tuple[int, Trajectory]] = []  # (step index, executed trajectory), with keep_motions
        self.clock = 0.0  # simulated time [s]
        self.ahead = PlanAhead(self.workers)  # every sync and plan goes through it (plan-ahead)
        self._steps = list(task.graph.steps)
        self._coupled: CoupledPlanner | None = None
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

    def sync(self, *sides: str, state=None) -> None:
        snap = state or self.world.snapshot()
        for s in sides or ("left", "right"):
            self.ahead.sync(s, snap)

    def plan_one(self, side: str, req: PlanRequest, state=None) -> PlanAnswer:
        """Plan on one worker (synced to ``state`` by :meth:`sync` first; default: the master world) -- or take its early answer."""
        return self.ahead.plan({side: (state or self.world.snapshot(), req)})[side]

    # -- requests --------------------------------------------------------------------------
    def _request(
        self,
        groups: tuple[str, ...],
        goals: list[ArmGoal],
        *,
        wall: bool,
        seed: int,
        deadline: float,
        allowed=(),
        world: World | None = None,
    ) -> PlanRequest:
        """A request from ``world`` (default: the master) to the goals of the moving arms."""
        world = world or self.world
        if len(goals) == 1 and goals[0].configuration is not None:
            goal = JointGoal((tuple(goals[0].configuration),))
        elif all(g.configuration is not None for g in goals):
            goal = JointGoal((tuple(np.concatenate([g.configuration for g in goals])),))
        else:
            poses = {}
            for g in goals:
                if g.configuration is not None:  # mixed: turn the joint goal into its TCP pose
                    q = world.q.copy()
                    q[self.spec.indices(self.spec.arm(g.side).group)] = g.configuration
                    poses[g.side] = (Pose.from_se3(self.kin.tcp_pose(q, g.side)),)
                else:
                    poses[g.side] = g.poses
            goal = PoseGoal(poses)
        allowed = tuple(a for g in goals for a in g.allowed) + tuple(allowed)
        return PlanRequest(groups, world.q.copy(), goal, world.snapshot(), wall=wall, allowed=allowed,
                           resolution_rad=self.settings.resolution_rad, deadline_s=deadline, planner=self.settings.planner, seed=seed,
                           timing=self.settings.timing, collision=self.settings.collision)  # fmt: skip

    def _seed(self, step: Step, k: int) -> int:
        return (self.settings.seed * 7919 + step.index * 16 + k) & 0x7FFFFFFF

    def _deadline(self, step: Step) -> float:
        ds = [o.deadline_s for o in step.ops if o.deadline_s] + ([step.deadline_s] if step.deadline_s else [])
        return min(ds) if ds else self.settings.deadline_s

    def _exec(self, traj: Trajectory, allowed, rep: StepReport) -> None:
        if self.ahead.recording:  # a dry run (plan-ahead) never moves anything
            raise Recorded()
        if self.cancel is not None and self.cancel.is_set():
            raise Cancelled()
        if rep.execution_s == 0.0:  # the step's planning is done: say so once, before its first motion
            self._emit("planned", {"index": rep.index, "strategy": rep.strategy, "reason": rep.reason,
                                   "planning_s": rep.planning_s, "planning_s_by_arm": dict(rep.planning_s_by_arm), "t_s": self.clock})  # fmt: skip
            self._emit("executing", {"index": rep.index, "duration_s": traj.duration, "t_s": self.clock})
        t0 = time.perf_counter()
        ex = execute(self.world, traj, self.settings.resolution_rad, allowed, self.settings.record, self.clock)
        if self.settings.realtime and ex.ok:  # the motion takes as long as it would on the robot
            pause = ex.duration_s - (time.perf_counter() - t0)
            if pause > 0:
                (self.cancel.wait if self.cancel is not None else time.sleep)(pause)
        if not ex.ok:
            raise StepFailed(
                "; ".join(ex.problems)
                if ex.problems
                else f"collision at t = {ex.duration_s:.3f} s: " + ", ".join(f"{c['a']} <-> {c['b']}" for c in ex.collisions),
                ex.collisions,
            )
        if ex.chain_error is not None:  # both hands on one object: what the simulator measured
            mm, deg = ex.chain_error[0] * 1000.0, math.degrees(ex.chain_error[1])
            rep.chain_error_mm = max(rep.chain_error_mm or 0.0, mm)
            rep.chain_error_deg = max(rep.chain_error_deg or 0.0, deg)
        rep.execution_s += ex.duration_s
        self.clock += ex.duration_s
        self.frames.extend(ex.frames)
        if self.settings.keep_motions:
            self.motions.append((rep.index, traj))

    def _check(self, ans: PlanAnswer, side: str) -> PlanResult:
        r = ans.result
        if not r.solved:
            raise StepFailed(f"{side}: {r.status}: {r.message}")
        return r

    # -- the run -----------------------------------------------------------------------------
    def run(self) -> RunReport:
        t0 = time.perf_counter()
        self.report.notes.append(self.regions.describe())
        try:
            self.start_workers()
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
                kind = {"ok": "done", "cancelled": "cancelled"}.get(rep.status, "failed")
                self._emit(kind, {**dataclasses.asdict(rep), "t_s": self.clock})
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
            self.report.plan_ahead_saving_s = self._plan_ahead_saving()
            self.report.plan_ahead_saved_s = sum(st.plan_ahead_saved_s for st in self.report.steps)
            self.stop_workers()
        return self.report

    def _emit(self, kind: str, data: dict) -> None:
        if self.on_event is not None:
            self.on_event(kind, data)

    def _plan_ahead_saving(self) -> float:
        """Thesis 7.1: planning step k+1 while step k executes would save min(plan, motion)."""
        s = self.report.steps
        return float(sum(min(s[k + 1].planning_s, s[k].execution_s) for k in range(len(s) - 1)))

    def run_step(self, step: Step) -> StepReport:
        ops = list(step.ops)
        rep = StepReport(step.index, step.span.line, step.describe(), [o.arm for o in ops], "", "", file=step.span.file)
        rep.t_start_s = self.clock
        saved = self.ahead.saved_s
        snapshot_q, snapshot_state, snapshot_released = self.world.q.copy(), self.world.state.copy(), dict(self.world.released)
        try:
            goals = {
                o.arm: arm_goal(o, self.spec, self.scene, self.world.state, self.world.q, self.start_q, self.kin, self.regions) for o in ops
            }
            validated = self._validated_goals(step, goals)
            if validated is not goals:
                # first to the goal configurations that validation chose (so that the world
                # runs as it was validated); if that cannot be planned, to any IK solution
                try:
                    return self._dispatch(step, validated, rep, snapshot_q, snapshot_state, snapshot_released, reraise=True)
                except StepFailed as exc:
                    self.world.q, self.world.state, self.world.released = snapshot_q.copy(), snapshot_state.copy(), dict(snapshot_released)
                    note = f"the validated goal configuration could not be reached ({exc}); planned to any goal instead"
                    rep = StepReport(step.index, step.span.line, step.describe(), [o.arm for o in ops], "", "", file=step.span.file)
                    rep.t_start_s = self.clock
                    rep.message = note
            return self._dispatch(step, goals, rep, snapshot_q, snapshot_state, snapshot_released)
        finally:
            rep.worker_restarts = sum(w.restarts - self._restarts0.get(s, 0) for s, w in self.workers.items())
            rep.t_end_s = self.clock
            rep.plan_ahead_saved_s = self.ahead.saved_s - saved

    def _validated_goals(self, step: Step, goals: dict[str, ArmGoal]) -> dict[str, ArmGoal]:
        """The goals with the arm configurations validation predicted for this step, where it has them."""
        pred = self._predictions.get(step.index)
        if pred is None or not pred.ok:
            return goals
        if pred.decision.strategy is Strategy.JOINT and not pred.decision.goal_pair:
            return goals  # no free pair was found offline (a forced joint step): the planner's own goal set
        out = dict(goals)
        for side, g in goals.items():
            q = pred.goals.get(side)
            if g.moves and q is not None and g.configuration is None:
                out[side] = dataclasses.replace(g, poses=(), configuration=np.asarray(q, float))
        return out if any(out[s] is not goals[s] for s in goals) else goals

    def _dispatch(
        self,
        step: Step,
        goals: dict[str, ArmGoal],
        rep: StepReport,
        snapshot_q,
        snapshot_state,
        snapshot_released,
        *,
        reraise: bool = False,
    ) -> StepReport:
        """Plan and execute one step to ``goals``; a failure is reported (or, with ``reraise``, raised)."""
        ops = list(step.ops)
        frames, motions, clock = len(self.frames), len(self.motions), self.clock
        try:
            moving = [o for o in ops if goals[o.arm].moves]
            if step.coupled:  # a hand-over, a two-handed grab or carry (executor/coupled.py)
                run_coupled(self, step, rep, lambda c: coupled_decision(c, self._forced()))
            elif not moving:
                rep.strategy, rep.reason = str(Strategy.HAND), "hands only"
                self.perform(step, [("op", o) for o in ops], rep)
            elif len(moving) == 1:
                rep.strategy, rep.reason = str(Strategy.SINGLE), f"one arm ({moving[0].arm}) moves"
                self._single(step, moving[0], goals[moving[0].arm], rep, [o for o in ops if o is not moving[0]])
            else:
                self._two_arm(step, goals, rep)
            rep.status = "ok"
            rep.holds = {side: a.object for side, a in sorted(self.world.state.attachments.items())}
        except StepFailed as exc:
            del self.frames[frames:], self.motions[motions:]
            self.clock = clock
            if reraise:
                raise
            rep.status, rep.collisions = "failed", exc.collisions
            rep.message = f"{rep.message}; {exc}" if rep.message else str(exc)
            self.world.q, self.world.state, self.world.released = snapshot_q, snapshot_state, snapshot_released
        except WorkerError as exc:
            rep.status, rep.message = "failed", str(exc)
            self.world.q, self.world.state, self.world.released = snapshot_q, snapshot_state, snapshot_released
        except Cancelled:
            rep.status = "cancelled"
            rep.message = "cancelled before its next motion: the world is as the last clean motion left it"
        return rep

    def _single(self, step: Step, op: Op, goal: ArmGoal, rep: StepReport, others: list[Op]) -> None:
        side = op.arm
        self.sync(side)
        req = self._request(
            (self.spec.arm(side).group,),
            [goal],
            wall=False,
            seed=self._seed(step, 0),
            deadline=self._deadline(step),
            allowed=self.world.contact_allowances(),
        )
        ans = self.plan_one(side, req)
        rep.planning_s = ans.elapsed_s
        rep.planning_s_by_arm = {side: ans.elapsed_s}
        r = self._check(ans, side)
        rep.path_length_rad, rep.collision_checks = r.path_length_rad, r.collision_checks
        rep.add_paths(r)
        self.perform(step, [("move", r.trajectory, req.allowed), ("op", op), *(("op", o) for o in others)], rep)

    def _two_arm(self, step: Step, goals: dict[str, ArmGoal], rep: StepReport) -> None:
        """The validated strategy (issue 10.8: what validate predicted is what runs), planned.

        The rule for a strategy that fails to plan (issue 10.7): one the classifier chose
        gives way to sequential, which is always possible, and the report says so
        (``escalated_from`` and ``message``); one the user forced (``--strategy`` or the
        script's ``using``) is kept, and the step fails with the reason.
        """
        live = self._decide(step, goals)  # also the IK solutions the sequential strategy starts from
        decision = self._planned.get(step.index, live)
        rep.strategy, rep.reason = str(decision.strategy), decision.reason
        if live.strategy is not decision.strategy:
            rep.message = f"validated as {decision.strategy}; on the world as executed the classifier would say {live.strategy}"
        if decision.strategy in (Strategy.PARALLEL, Strategy.JOINT):
            run = self._parallel if decision.strategy is Strategy.PARALLEL else self._joint
            try:
                return run(step, goals, rep)
            except StepFailed as exc:
                if decision.forced:
                    raise StepFailed(f"{decision.strategy} (forced) could not be planned: {exc}", exc.collisions) from None
                what = "parallel" if decision.strategy is Strategy.PARALLEL else "14-DOF"
                rep.escalated_from = str(decision.strategy)
                rep.message = f"{what} planning failed ({exc}): planned sequentially instead"
                rep.reason = f"{rep.reason}; {rep.message}"
        rep.strategy = str(Strategy.SEQUENTIAL)
        self._sequential(step, goals, rep)

    def _forced(self) -> Strategy | None:
        return None if self.settings.strategy == "auto" else Strategy(self.settings.strategy)

    def coupled_planner(self) -> CoupledPlanner:
        """The planner of hand-overs and two-handed steps, built when a script first needs it."""
        if self._coupled is None:
            self._coupled = CoupledPlanner(self.spec, self.scene, CheckerCache(self.spec, self.scene))
        return self._coupled

    def _decide(self, step: Step, goals: dict[str, ArmGoal], world: World | None = None) -> Decision:
        world = world or self.world
        forced = self._forced()
        allowed = tuple(a for g in goals.values() for a in g.allowed) + world.contact_allowances()
        chk = CollisionChecker(self.spec, self.scene, world.state, wall=False, moving=list(self.spec.arm_groups), allowed=allowed)
        sols = {side: solve_goal(self.ik, world, g, chk, k=IK_CANDIDATES)[0] for side, g in goals.items()}
        if world is self.world:
            self._ik_solutions = sols
        return decide(
            self.spec,
            self.scene,
            self.kin,
            self.regions,
            world,
            step,
            goals,
            sols,
            forced,
            f"forced by --strategy {self.settings.strategy}",
            chk,
        )

    def _parallel_requests(self, step: Step, goals, world: World) -> dict[str, PlanRequest]:
        deadline = self._deadline(step)
        allowed = world.contact_allowances()
        return {
            s: self._request(
                (self.spec.arm(s).group,), [goals[s]], wall=True, seed=self._seed(step, k), deadline=deadline, allowed=allowed, world=world
            )
            for k, s in enumerate(("left", "right"))
        }

    def _parallel(self, step: Step, goals, rep: StepReport) -> None:
        self.sync()
        reqs = self._parallel_requests(step, goals, self.world)
        answers = self._plan_both(reqs)
        rep.planning_s_by_arm = {s: a.elapsed_s for s, a in answers.items()}
        rep.planning_s = max(rep.planning_s_by_arm.values())  # thesis 5.2.1.3: the slower arm
        a, b = answers["left"], answers["right"]
        rep.planner_overlap_s = max(0.0, min(a.started + a.elapsed_s, b.started + b.elapsed_s) - max(a.started, b.started))
        rl, rr = self._check(a, "left"), self._check(b, "right")
        rep.path_length_rad = rl.path_length_rad + rr.path_length_rad
        rep.add_paths(rl, rr)
        rep.collision_checks = rl.collision_checks + rr.collision_checks
        merged = rl.trajectory.merge(rr.trajectory)
        self.perform(step, [("move", merged, reqs["left"].allowed + reqs["right"].allowed), *(("op", o) for o in step.ops)], rep)

    def _plan_both(self, reqs: dict[str, PlanRequest]) -> dict[str, PlanAnswer]:
        """Both requests at once, each on its side's worker (synced to the request's world)."""
        return self.ahead.plan({s: (r.state, r) for s, r in reqs.items()})

    # -- execution -----------------------------------------------------------------------------
    def perform(self, step: Step, actions: list[tuple], rep: StepReport) -> None:
        """Run a fully planned step: ("move", trajectory, allowed contacts) and ("op", Op) in order.

        With plan-ahead, the next step is planned first, from the world these actions will
        leave, while they execute.
        """
        if self.settings.plan_ahead:
            self._plan_ahead(step, actions)
        for act in actions:
            if act[0] == "move":
                self._exec(act[1], act[2], rep)
            elif act[0] == "do":  # a coupled step's effect on the world (executor/coupled.py)
                act[1](self.world)
                if act[2] == "transfer":
                    rep.transfer_t_s = self.clock
            else:
                problem = apply_op(self.spec, self.scene, self.kin, self.world, act[1], None)
                if problem and act[1].kind is OpKind.OPEN:  # it would drop what it holds (validation says so too)
                    raise StepFailed(problem)

    def _plan_ahead(self, step: Step, actions: list[tuple]) -> None:
        """Dry-run the next step on the predicted world: its requests go to the workers (executor/ahead.py)."""
        if step.index + 1 >= len(self._steps) or self.ahead.pending:
            return
        nxt = self._steps[step.index + 1]
        future = self.world.fork()
        for act in actions:
            if act[0] == "move":
                future.q[[self.spec.joint_index(j) for j in act[1].joint_names]] = act[1].end
            elif act[0] == "do":
                act[1](future)
            else:
                apply_op(self.spec, self.scene, self.kin, future, act[1], None)
        master, solutions, recording = self.world, getattr(self, "_ik_solutions", None), self.ahead.recording
        self.world, self.ahead.recording = future, True
        try:
            self.run_step(nxt)  # a step without motion goes on to plan the one after it
        except Recorded:
            pass
        except Exception as exc:  # the step will meet (and report) it when it runs for real
            log.debug("planning step %d ahead stopped: %s", nxt.index, exc)
        finally:
            self.world, self.ahead.recording = master, recording
            self._ik_solutions = solutions

    def _joint(self, step: Step, goals, rep: StepReport) -> None:
        self.sync("left")
        req = self._request(
            self.spec.arm_groups,
            [goals["left"], goals["right"]],
            wall=False,
            seed=self._seed(step, 2),
            deadline=self._deadline(step),
            allowed=self.world.contact_allowances(),
        )
        ans = self.plan_one("left", req)
        rep.planning_s = ans.elapsed_s
        rep.planning_s_by_arm = {"both": ans.elapsed_s}
        r = self._check(ans, "14-DOF")
        rep.path_length_rad, rep.collision_checks = r.path_length_rad, r.collision_checks
        rep.add_paths(r)
        self.perform(step, [("move", r.trajectory, req.allowed), *(("op", o) for o in step.ops)], rep)

    def _sequential(self, step: Step, goals, rep: StepReport) -> None:
        run_sequential(self, step, goals, rep)

    def _tcp_y(self, arm_q: np.ndarray, side: str) -> float:
        q = self.world.q.copy()
        q[self.spec.indices(self.spec.arm(side).group)] = arm_q
        return float(self.kin.tcp_pose(q, side).translation[1])

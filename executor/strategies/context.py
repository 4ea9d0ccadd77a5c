"""What every strategy plans with: the task's facts, the world it plans on, the workers.

A :class:`StepContext` is the one service a strategy sees (py_trees' rule: a composite does not
reach inside its children, nor they inside it): plan requests built from a world, the
seeds and deadlines of a step, planning on the workers (through plan-ahead), the check of an
answer, and the IK and classifier facts of the world. Its ``world`` is the master world of
the run -- or, while the next step is planned ahead, the world the current step will leave.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from dsl.graph import Step
from executor.ahead import PlanAhead
from executor.classify import Decision, Strategy
from executor.errors import StepFailed
from executor.goals import ArmGoal, arm_goal
from executor.load import LoadedTask
from executor.predict import IK_CANDIDATES, CheckerCache, StepPrediction, decide, solve_goal
from executor.regions import regions_for
from executor.world import World
from planners.request import JointGoal, PlanRequest, PlanResult, PoseGoal
from robots.collision import CollisionChecker
from robots.ik import IKSolver
from robots.kinematics import Kinematics, pose_error
from robots.world import Pose

STALE_GOAL = (0.002, np.radians(1.0))  # a validated goal further than this from every goal pose is stale ...
FOLLOW_GOAL = (0.03, np.radians(10.0))  # ... and moved onto the nearest within this by a local IK solve (else not used)


@dataclasses.dataclass(frozen=True)
class PlanSettings:
    """The run's settings that decide a plan (a subset of the runner's)."""

    seed: int
    strategy: str  # auto | parallel | joint | sequential
    planner: str
    deadline_s: float
    resolution_rad: float
    timing: str
    collision: str
    approach_m: float = 0.0  # > 0: allowed contacts only on straight pieces at a motion's ends (planners/approach.py)
    search: str = "ompl"  # ompl | compiled (planners/rrt_kernel.py)
    searches: int = 1  # PlanRequest.searches


class StepContext:
    def __init__(self, task: LoadedTask, settings: PlanSettings, predictions: list[StepPrediction], ahead: PlanAhead, world: World) -> None:
        self.task, self.settings, self.ahead, self.world = task, settings, ahead, world
        self.spec, self.scene = task.spec, task.scene
        self.steps = list(task.graph.steps)
        self.kin = Kinematics(self.spec)
        self.regions = regions_for(self.spec, self.scene)
        self.ik = {s: IKSolver(self.spec, s) for s in self.spec.arms}
        self.start_q = self.spec.configuration(task.graph.start or self.scene.start)
        self.predictions: dict[int, StepPrediction] = {p.step.index: p for p in predictions}
        self.planned: dict[int, Decision] = {p.step.index: p.decision for p in predictions if p.step.two_arm}
        self.ik_solutions: dict[str, list[np.ndarray]] = {}  # the last two-arm decision's (the sequential strategy starts from them)
        self._coupled = None

    # -- a step's seeds, deadline, strategy setting --------------------------------------------
    def seed(self, step: Step, k: int) -> int:
        return (self.settings.seed * 7919 + step.index * 16 + k) & 0x7FFFFFFF

    def deadline(self, step: Step) -> float:
        ds = [o.deadline_s for o in step.ops if o.deadline_s] + ([step.deadline_s] if step.deadline_s else [])
        return min(ds) if ds else self.settings.deadline_s

    def forced(self) -> Strategy | None:
        return None if self.settings.strategy == "auto" else Strategy(self.settings.strategy)

    def goals(self, step: Step, world: World) -> list[tuple[str, dict[str, ArmGoal]]]:
        """The goal sets a step tries in turn, (what they are, the set): first with the
        configurations validation predicted, where they still reach (the world runs as it was
        validated); then the planner's own (each arm's goal in ``world``); last, for a joint
        step, its validated pair moved onto an object physics moved since (the pair was chosen
        together, where the planner's own set judges each arm where the other stands now: a
        crossed swap has no goal there)."""
        goals = {o.arm: arm_goal(o, self.spec, self.scene, world.state, world.q, self.start_q, self.kin, self.regions) for o in step.ops}
        pred = self.predictions.get(step.index)
        if pred is None or not pred.ok or (pred.decision.strategy is Strategy.JOINT and not pred.decision.goal_pair):
            return [("any goal", goals)]  # nothing predicted, or a forced joint step without a free pair: the planner's goal set
        validated = self._validated(world, pred, goals, follow=False)
        tries = [("validation chose", validated)] if validated is not goals else []
        tries.append(("any goal", goals))
        if pred.decision.strategy is Strategy.JOINT:
            moved = self._validated(world, pred, goals, follow=True)
            if moved is not goals and _differs(moved, validated):
                tries.append(("validation chose, moved onto the object as measured", moved))
        return tries

    def _validated(self, world: World, pred, goals: dict[str, ArmGoal], follow: bool) -> dict[str, ArmGoal]:
        """``goals`` with each arm's validated configuration where it still reaches (``_reaching``);
        ``goals`` itself where none does."""
        out = dict(goals)
        for side, g in goals.items():
            q = pred.goals.get(side)
            q = self._reaching(world, side, np.asarray(q, float), g, follow) if g.moves and q is not None and g.configuration is None else None
            if q is not None:
                out[side] = dataclasses.replace(g, poses=(), configuration=q)
        return out if any(out[s] is not goals[s] for s in goals) else goals

    def _reaching(self, world: World, side: str, q: np.ndarray, goal: ArmGoal, follow: bool) -> np.ndarray | None:
        """The validated configuration, where it still puts the TCP on one of the goal's poses in
        ``world``; with ``follow``, where physics moved the object since validation (by up to
        FOLLOW_GOAL), the same posture moved onto its nearest pose by a local IK solve -- the
        pair validation chose together kept (the planner's own goal set judges each arm where
        the other stands now: a crossed swap has none), its few millimetres corrected; else None."""
        x = world.q.copy()
        x[self.spec.indices(self.spec.arm(side).group)] = q
        T = self.kin.tcp_pose(x, side)
        errors = [pose_error(T, p.to_se3()) for p in goal.poses]
        if any(e[0] < STALE_GOAL[0] and e[1] < STALE_GOAL[1] for e in errors):
            return q
        k = min(range(len(errors)), key=lambda i: errors[i][0] + 0.1 * errors[i][1], default=None)
        if not follow or k is None or errors[k][0] > FOLLOW_GOAL[0] or errors[k][1] > FOLLOW_GOAL[1]:
            return None
        return self.ik[side].local(x, goal.poses[k].to_se3())

    # -- requests ----------------------------------------------------------------------------------
    def request(self, groups: tuple[str, ...], goals: list[ArmGoal], *, wall: bool, seed: int, deadline: float, allowed=(),
                world: World | None = None) -> PlanRequest:  # fmt: skip
        """A request from ``world`` (default: the context's) to the goals of the moving arms."""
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
        s = self.settings
        return PlanRequest(groups, world.q.copy(), goal, world.snapshot(), wall=wall, allowed=allowed, resolution_rad=s.resolution_rad,
                           deadline_s=deadline, planner=s.planner, seed=seed, timing=s.timing, collision=s.collision,
                           approach_m=s.approach_m, search=s.search, searches=s.searches)  # fmt: skip

    # -- the workers ---------------------------------------------------------------------------------
    def plan(self, reqs: dict[str, PlanRequest], labels: dict[str, str] | None = None) -> dict[str, PlanResult]:
        """Each request on its side's worker, synced to the request's world, all at once (plan-ahead's
        early answers taken where they match); a failed one raises StepFailed, named by ``labels``.
        The wall-clock planning times and starts are left in ``elapsed`` and ``started``."""
        for side, r in reqs.items():
            self.ahead.sync(side, r.state)
        answers = self.ahead.plan({s: (r.state, r) for s, r in reqs.items()})
        self.elapsed = {s: a.elapsed_s for s, a in answers.items()}
        self.started = {s: a.started for s, a in answers.items()}
        for side, a in answers.items():
            if not a.result.solved:
                raise StepFailed(f"{(labels or {}).get(side, side)}: {a.result.status}: {a.result.message}")
        return {s: a.result for s, a in answers.items()}

    def plan_one(self, side: str, req: PlanRequest, label: str | None = None) -> tuple[PlanResult, float]:
        """One request on one worker: its result (checked) and its planning time [s]."""
        res = self.plan({side: req}, {side: label or side})[side]
        return res, self.elapsed[side]

    # -- facts of the world -----------------------------------------------------------------------------
    def decide(self, step: Step, goals: dict[str, ArmGoal]) -> Decision:
        """Fig. 5.9 on the world as it is now (the IK solutions kept for the sequential strategy)."""
        world = self.world
        allowed = tuple(a for g in goals.values() for a in g.allowed) + world.contact_allowances()
        chk = CollisionChecker(self.spec, self.scene, world.state, wall=False, moving=list(self.spec.arm_groups), allowed=allowed)
        sols = {side: solve_goal(self.ik, world, g, chk, k=IK_CANDIDATES)[0] for side, g in goals.items()}
        self.ik_solutions = sols
        forced = self.forced()
        return decide(self.spec, self.scene, self.kin, self.regions, world, step, goals, sols, forced,
                      f"forced by --strategy {self.settings.strategy}", chk)  # fmt: skip

    def coupled_planner(self):
        """The planner of hand-overs and two-handed steps, built when a script first needs it."""
        if self._coupled is None:
            from executor.coupled import CoupledPlanner

            self._coupled = CoupledPlanner(self.spec, self.scene, CheckerCache(self.spec, self.scene))
        return self._coupled

    def tcp_y(self, arm_q: np.ndarray, side: str) -> float:
        q = self.world.q.copy()
        q[self.spec.indices(self.spec.arm(side).group)] = arm_q
        return float(self.kin.tcp_pose(q, side).translation[1])


def _differs(a: dict[str, ArmGoal], b: dict[str, ArmGoal]) -> bool:
    """Whether two goal sets ask for other configurations."""
    return any((a[s].configuration is None) != (b[s].configuration is None)
               or (a[s].configuration is not None and not np.array_equal(a[s].configuration, b[s].configuration)) for s in a)  # fmt: skip

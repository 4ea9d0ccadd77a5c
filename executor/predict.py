"""Offline kinematic validation: follow the world through the steps without planning.

For every operation the arm's goal is solved by IK (collision-free in the world as it
will be at that moment, the other arm where it will stand); grabs attach, places put
objects down (which must rest on a support and overlap nothing); every two-arm step
gets its predicted strategy with the reason (fig. 5.9).
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dsl.errors import Diagnostic
from dsl.graph import Op, OpGraph, OpKind, Step
from executor.causes import explain, named_contacts
from executor.classify import ArmSituation, Decision, Strategy, classify
from executor.goals import ArmGoal, arm_goal, carried_radius, target_pose
from executor.regions import regions_for
from executor.world import World, apply_op, assume_done, placement_problem, touch_at_start
from robots.collision import CollisionChecker
from robots.grasping import tcp_T_object
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.scene import Scene
from robots.spec import RobotSpec
from robots.world import Attachment, WorldState

if TYPE_CHECKING:  # executor.coupled (ruckig, the planners' timing) is imported where a script has a coupled step
    from executor.coupled import Coupled, CoupledPlanner

IK_CANDIDATES = 6  # per pose, for the combined-goal check


@dataclass
class StepPrediction:
    step: Step
    decision: Decision
    goals: dict[str, np.ndarray]  # side -> predicted arm configuration
    ok: bool = True
    retreat: np.ndarray | None = None  # sequential: the first arm's retreat configuration
    coupled: Coupled | None = None  # a hand-over or two-handed step: what it does (executor/coupled.py)
    holds: dict[str, str] = dataclasses.field(default_factory=dict)  # after the step: side -> object in that hand


class CheckerCache:
    """One collision model per setting (wall, moving groups), pointed at each world in turn.

    A checker's geometry is built once per script; a new world only moves objects and
    switches pairs (:meth:`CollisionChecker.retarget`), so validation costs no model
    build per step (issue 10.14/10.15). A checker returned by :meth:`get` checks that
    world until the next :meth:`get` with the same setting.
    """

    def __init__(self, spec: RobotSpec, scene: Scene) -> None:
        self.spec, self.scene = spec, scene
        self._models: dict[tuple, CollisionChecker] = {}
        self.built = 0

    def get(self, state: WorldState, *, wall: bool, moving: list[str], allowed, absent: frozenset[str] = frozenset(),
            padding: float | None = None, ignore: frozenset[str] = frozenset()) -> CollisionChecker:  # fmt: skip
        """``absent``: arms left out (CollisionChecker's); ``ignore``: objects left out of the world."""
        key = (wall, tuple(moving), absent, padding)
        chk = self._models.get(key)
        if chk is None:
            chk = self._models[key] = CollisionChecker(
                self.spec, self.scene, state, wall=wall, moving=moving, allowed=allowed, absent=absent, padding=padding, ignore=ignore
            )
            self.built += 1
        else:
            chk.retarget(state, allowed, ignore)
        return chk


POSES_WITH_SOLUTIONS = 4  # stop once this many goal poses have solutions


def solve_goal(ik: dict[str, IKSolver], world: World, goal: ArmGoal, chk: CollisionChecker, *, k: int = 1,
               reach: bool = True) -> tuple[list[np.ndarray], bool]:  # fmt: skip
    """Collision-free arm configurations for a goal (nearest first), and whether any IK existed.

    ``chk`` checks the world before the step (both arms where they stand). ``reach``: where
    none is free, ask whether any pose is reachable at all (for the message; False: not asked,
    the second value is then only whether a free one exists).
    """
    spec = world.spec
    idx = spec.indices(spec.arm(goal.side).group)
    if goal.configuration is not None:
        if np.max(np.abs(world.q[idx] - goal.configuration)) < 1e-9:
            return [goal.configuration], True  # it stands there already: nothing moves, nothing new touches
        q = world.q.copy()
        q[idx] = goal.configuration
        return ([goal.configuration] if chk.is_free(q) else []), True
    sols: list[np.ndarray] = []
    hits = 0
    for pose in goal.poses:
        res = ik[goal.side].solve(world.q, pose.to_se3(), collision_free=chk.is_free, max_solutions=k)
        if res.found:
            sols.extend(res.solutions)
            hits += 1
            if hits >= POSES_WITH_SOLUTIONS or goal.preference:
                break  # poses in order of preference: the first that has a solution
    # none free: is any pose reachable at all (it collides) or none (out of reach)? Asked only then
    any_ik = bool(sols) or (reach and any(ik[goal.side].solve(world.q, p.to_se3(), max_solutions=1).found for p in goal.poses))
    sols.sort(key=lambda s: float(np.linalg.norm(s - world.q[idx])))
    return sols[: max(k, 1) * 4], any_ik


@dataclass
class SequentialPlan:
    """Fig. 5.8: who goes first, to where, where it retreats, and the second arm's world."""

    first: Op
    second: Op
    first_q: np.ndarray  # the first arm's goal configuration
    retreat_q: np.ndarray  # ... and its retreat out of the shared band
    retreat_goal: ArmGoal
    retreat_allowed: tuple
    plan_world: World  # after the first arm's operation (it stands at its goal)
    second_world: World  # the first arm at its retreat, its object where it will be
    second_goal: ArmGoal
    retreat_blocked: str = ""  # no free retreat pose, and back where it started collides: what with (the run would fail there)


def sequential_plan(
    spec,
    scene,
    kin,
    ik,
    regions,
    start_q,
    world: World,
    step: Step,
    goals,
    sols,
    checkers: CheckerCache | None = None,
    first: str | None = None,
) -> SequentialPlan | None:
    """The sequential strategy's fixed part, the same for validation and the run (None: no goal for the first arm).

    ``first``: the arm that must go first (the other's goal is free only once it has left).
    """
    dist = {}
    for o in step.ops:  # the arm whose TCP travels less goes first (ties: left) -- unless ``first`` says
        start = kin.tcp_pose(world.q, o.arm).translation
        dist[o.arm] = abs(goals[o.arm].target_y(kin, world.q, spec) - start[1]) + 1e-3 * (o.arm == "right")
    a = step.op(first or min(dist, key=dist.get))
    b = step.op("right" if a.arm == "left" else "left")
    if not sols.get(a.arm):
        return None
    plan_world = world.fork()
    a_q = sols[a.arm][0]
    apply_op(spec, scene, kin, plan_world, a, a_q)
    retreat_op = Op(-1, OpKind.RETREAT, a.arm, a.span)
    retreat_goal = arm_goal(retreat_op, spec, scene, plan_world.state, plan_world.q, start_q, kin, regions)
    retreat_allowed = plan_world.contact_allowances()
    checkers = checkers or CheckerCache(spec, scene)
    chk = checkers.get(plan_world.state, wall=False, moving=[spec.arm(a.arm).group], allowed=retreat_allowed)
    found, _ = solve_goal(ik, plan_world, retreat_goal, chk, k=1)
    retreat_q = found[0] if found else world.q[spec.indices(spec.arm(a.arm).group)].copy()  # none: back to where it started
    blocked = ""
    if not found:  # ... holding what it just took, where another object may stand by now
        back = plan_world.q.copy()
        back[spec.indices(spec.arm(a.arm).group)] = retreat_q
        if not chk.is_free(back):
            blocked = named_contacts(chk.contacts(back))
    b_world = plan_world.fork()
    b_world.released.pop(a.arm, None)
    b_world.q[spec.indices(spec.arm(a.arm).group)] = retreat_q
    b_goal = arm_goal(b, spec, scene, b_world.state, b_world.q, start_q, kin, regions)
    return SequentialPlan(a, b, a_q, retreat_q, retreat_goal, retreat_allowed, plan_world, b_world, b_goal, blocked)


def decide(
    spec,
    scene,
    kin,
    regions,
    world: World,
    step: Step,
    goals: dict[str, ArmGoal],
    sols: dict[str, list[np.ndarray]],
    forced: Strategy | None,
    forced_by: str,
    chk: CollisionChecker | None = None,
    checkers: CheckerCache | None = None,
) -> Decision:
    """Fig. 5.9 for a two-arm step, with the combined-goal collision check."""
    sit = {}
    for side in ("left", "right"):
        g = goals[side]
        sit[side] = ArmSituation(
            side,
            float(kin.tcp_pose(world.q, side).translation[1]),
            g.target_y(kin, world.q, spec),
            carried_radius(scene, world.state, side),
            bool(sols[side]),
        )
    combined: bool | None = None
    pair: dict[str, np.ndarray] = {}
    if sols["left"] and sols["right"]:
        allowed = goals["left"].allowed + goals["right"].allowed + world.contact_allowances()
        chk = chk or CollisionChecker(spec, scene, world.state, wall=False, moving=list(spec.arm_groups), allowed=allowed)
        combined = False
        q = world.q.copy()
        li, ri = spec.indices(spec.arm("left").group), spec.indices(spec.arm("right").group)
        for a, b in itertools.islice(itertools.product(sols["left"][:IK_CANDIDATES], sols["right"][:IK_CANDIDATES]), 36):
            q[li], q[ri] = a, b
            if chk.is_free(q):
                combined = True
                pair = {"left": a, "right": b}
                break
    wall_clear = True
    if step.hint and forced is None:
        forced, forced_by = Strategy(step.hint), f"`using {step.hint}` in the script"
    # the wall only matters where the thresholds already say "disjoint" (5.1.2), or where
    # parallel is forced (both arms then plan with it)
    outside = all(regions.disjoint(a.side, y, a.carried_radius) for a in sit.values() for y in (a.start_y, a.goal_y))
    if (outside or forced is Strategy.PARALLEL) and sols["left"] and sols["right"]:
        checkers = checkers or CheckerCache(spec, scene)
        walled = checkers.get(
            world.state,
            wall=True,
            moving=list(spec.arm_groups),
            allowed=goals["left"].allowed + goals["right"].allowed + world.contact_allowances(),
        )
        q = world.q.copy()
        wall_clear = walled.is_free(q)
        q[spec.indices(spec.arm("left").group)], q[spec.indices(spec.arm("right").group)] = sols["left"][0], sols["right"][0]
        wall_clear = wall_clear and walled.is_free(q)
    d = classify(sit["left"], sit["right"], regions, combined, forced, forced_by, wall_clear)
    return dataclasses.replace(d, goal_pair=pair) if d.strategy is Strategy.JOINT and pair else d


def predict(
    graph: OpGraph, spec: RobotSpec, scene: Scene, *, forced: Strategy | None = None, initial: World | None = None
) -> tuple[list[StepPrediction], list[Diagnostic]]:
    """Every step's strategy and goal configurations, from the script's start (or ``initial``,
    the world a served robot is in), and every kinematic problem."""
    p = _Predictor(graph, spec, scene, forced, initial)
    out: list[StepPrediction] = []
    for step in graph.steps:
        pred = p.step(step)
        pred.holds = {side: a.object for side, a in sorted(p.world.state.attachments.items())}  # validate --verbose, the report
        out.append(pred)
        for op in step.ops:  # where each arm stands now, for naming an arm in the way
            if op.kind not in (OpKind.OPEN, OpKind.CLOSE):
                p.last_act[op.arm] = f"stands where line {op.span.line} (`{op.describe()}`) left it"
    return out, _once(p.diags)


class _Predictor:
    """The world validation follows through the steps, and what it found (``diags``)."""

    def __init__(self, graph: OpGraph, spec: RobotSpec, scene: Scene, forced: Strategy | None, initial: World | None) -> None:
        self.graph, self.spec, self.scene, self.forced = graph, spec, scene, forced
        self.kin = Kinematics.shared(spec)
        self.regions = regions_for(spec, scene)
        self.ik = {s: IKSolver(spec, s) for s in spec.arms}
        self.checkers = CheckerCache(spec, scene)
        self.start = spec.configuration(graph.start or scene.start)
        self.start_name = graph.start or scene.start
        self.world = World(spec, scene, self.start)
        self.diags: list[Diagnostic] = []
        self.last_act: dict[str, str] = {}  # side -> where that arm stands, in words
        self.coupled: CoupledPlanner | None = None
        if initial is not None:
            self.world.q, self.world.state, self.world.released = initial.q.copy(), initial.state.copy(), dict(initial.released)
        else:
            self._start_contacts()

    def _start_contacts(self) -> None:
        """20.3: a start in contact is said at the `start` line, before any step fails on it."""
        w = self.world
        touching = touch_at_start(w, self.checkers.get(w.state, wall=False, moving=list(self.spec.arm_groups), allowed=()))
        if touching and self.graph.start_span is not None:
            self.diags.append(
                Diagnostic(
                    self.graph.start_span,
                    f"the start configuration '{self.start_name}' is in contact: " + ", ".join(f"{a} <-> {b}" for a, b in touching),
                    "a hand's first motion may leave such a contact; a motion back into it (`home`) collides while "
                    "the object stands there -- choose another start, or move the object in the scene",
                    severity="warning",
                )
            )

    def step(self, step: Step) -> StepPrediction:
        spec, scene, world = self.spec, self.scene, self.world
        if step.coupled:
            from executor.coupled import CoupledPlanner, carry_target

            self.coupled = self.coupled or CoupledPlanner(spec, scene, self.checkers)
            return predict_coupled(
                self.coupled, world, step, self.diags, self.forced, carry_target(self.graph.steps, step, scene, world.state)
            )
        blocked = [op for op in step.ops if op.kind is OpKind.PLACE and op.arm not in world.state.attachments]
        if blocked:  # its grab failed (reported there): nothing to predict for this step
            for op in blocked:
                assume_done(scene, world, op)
            return StepPrediction(
                step, Decision(Strategy.SINGLE, f"not predicted: {blocked[0].describe()} follows a grab that failed"), {}, False
            )
        goals = {op.arm: arm_goal(op, spec, scene, world.state, world.q, self.start, self.kin, self.regions) for op in step.ops}
        moving = [op for op in step.ops if goals[op.arm].moves]
        sols, failed, after_other = self._solve(step, goals, moving)
        ok = not failed
        if step.two_arm and len(moving) == 2:
            decision, ok = self._two_arm(step, goals, sols, moving, after_other, ok)
        elif moving:
            decision = Decision(Strategy.SINGLE, f"one arm ({moving[0].arm}) moves; the other stands still")
        else:
            decision = Decision(Strategy.HAND, "hands only")
        chosen = dict(decision.goal_pair) if decision.goal_pair else {side: s[0] for side, s in sols.items() if s}
        if decision.strategy is Strategy.SEQUENTIAL and ok and len(moving) == 2:
            seq = sequential_plan(
                spec, scene, self.kin, self.ik, self.regions, self.start, world, step, goals, sols, self.checkers, decision.first
            )
            if seq is not None:  # the world as the run will leave it: the first arm at its retreat
                return self._sequential(step, seq, decision, chosen)
        for op in step.ops:
            if op.arm in failed:
                assume_done(scene, world, op)
                continue
            problem = apply_op(spec, scene, self.kin, world, op, chosen.get(op.arm))
            if problem:
                ok = False
                self.diags.append(Diagnostic(op.span, problem))
        return StepPrediction(step, decision, chosen, ok)

    def _checker(self, step: Step, goals, leaving: set[str], absent: frozenset[str] = frozenset()) -> CollisionChecker:
        # a hand may touch what it let go of last only while it leaves it: at its goal it must
        # be clear of it (else the next motion starts in contact); an arm still standing may
        w = self.world
        still = tuple(a for a in w.contact_allowances() if a[1] not in leaving)
        goal_allowed = tuple(a for g in goals.values() for a in g.allowed)
        groups = [self.spec.arm(op.arm).group for op in step.ops]
        return self.checkers.get(w.state, wall=False, moving=groups, allowed=goal_allowed + still, absent=absent)

    def _solve(self, step: Step, goals, moving) -> tuple[dict[str, list[np.ndarray]], set[str], dict[str, str]]:
        """Each arm's goal configurations, the arms that have none (said), and the arms whose goal
        is free only once the other arm has left (``after_other``: side -> the other side)."""
        sols: dict[str, list[np.ndarray]] = {}
        failed: set[str] = set()
        after_other: dict[str, str] = {}
        for op in step.ops:
            g = goals[op.arm]
            sols[op.arm] = []
            if not g.moves:
                continue
            problem = placement_problem(self.scene, self.world.state, op) if op.kind is OpKind.PLACE else None
            if problem:  # geometry first: IK would only say "collides" or "out of reach"
                failed.add(op.arm)
                self.diags.append(Diagnostic(op.span, f"{op.describe()}: {problem}"))
                continue
            found, any_ik = solve_goal(self.ik, self.world, g, self._checker(step, goals, {op.arm}), k=IK_CANDIDATES if step.two_arm else 1)
            other = "right" if op.arm == "left" else "left"
            if not found and any_ik and len(moving) == 2:
                # the other arm moves in this step too: judge this goal where it will have gone
                # (a crossed swap; the combined check then pairs the two goals)
                found, _ = solve_goal(self.ik, self.world, g, self._checker(step, goals, {op.arm}, frozenset({other})), k=IK_CANDIDATES)
                if found:
                    after_other[op.arm] = other
            sols[op.arm] = found
            if not found:
                failed.add(op.arm)
                f = explain(op, g, self.world.q, self._checker(step, goals, {op.arm}), self.ik, any_ik, self.last_act, self.start_name)
                self.diags.append(Diagnostic(op.span, f.message, f.hint, source_line="", notes=f.notes))
        return sols, failed, after_other

    def _two_arm(self, step: Step, goals, sols, moving, after_other: dict[str, str], ok: bool) -> tuple[Decision, bool]:
        """Fig. 5.9 for a two-arm step, and what a forced strategy cannot do (said)."""
        chk = self._checker(step, goals, {op.arm for op in moving})  # both arms at their goals
        d = decide(
            self.spec,
            self.scene,
            self.kin,
            self.regions,
            self.world,
            step,
            goals,
            sols,
            self.forced,
            "forced by --strategy",
            chk,
            self.checkers,
        )
        if after_other:  # reported: the goal was judged where the other arm will be
            freed = "; ".join(f"the {s} goal is free only once the {o} arm has left" for s, o in sorted(after_other.items()))
            first = next(iter(after_other.values())) if len(after_other) == 1 else None
            d = dataclasses.replace(d, reason=f"{d.reason}; {freed}", first=first)
            if d.strategy is Strategy.SEQUENTIAL and first is None:
                ok = False  # neither arm can go first, and the two goals collide together
                self.diags.append(Diagnostic(step.span, f"{step.describe()}: each arm's goal lies where the other hand stands, and the two "
                                             "goal configurations collide together: neither arm can go first, nor can both move at once",
                                             "move one arm out of the way first (a `home` or `retreat` step before this one), or swap the targets"))  # fmt: skip
        head = f"{d.strategy} ({d.reason.split(';')[0]})"
        if d.forced and d.strategy is Strategy.JOINT and d.combined_free is False:
            # no free pair among the first IK candidates: a warning, not an error -- the 14-DOF
            # planner searches a larger goal set, and the run will try (a forced strategy is kept)
            self.diags.append(Diagnostic(step.span, f"{head}: no pair of the arms' first {IK_CANDIDATES} goal configurations each is "
                                         "collision-free together; the 14-DOF plan may fail at this step",
                                         "use sequential for this step (or leave the choice to bimanual)", severity="warning"))  # fmt: skip
        if d.forced and d.strategy is Strategy.PARALLEL and not d.wall_clear:
            ok = False  # run would plan both arms with the wall and fail: say so now (issue 10.6)
            self.diags.append(Diagnostic(step.span, f"{head}: an arm touches the virtual wall at its start or goal, so the two arms "
                                         "cannot be planned apart", "use joint or sequential for this step (or leave the choice to bimanual)"))  # fmt: skip
        return d, ok

    def _sequential(self, step: Step, seq: SequentialPlan, decision: Decision, chosen) -> StepPrediction:
        """The second arm's goal in the world where the first stands at its retreat; the world follows both."""
        spec, w2 = self.spec, seq.second_world
        if seq.retreat_blocked:
            self.diags.append(Diagnostic(seq.first.span, f"{seq.first.describe()}: the {seq.first.arm} arm goes first (sequential), then finds no "
                                         f"free retreat out of the shared band, and back where it started it collides: {seq.retreat_blocked}",
                                         "pair this with another operation, or give the other arm this step alone"))  # fmt: skip
            return StepPrediction(step, decision, chosen, False)
        b_chk = self.checkers.get(w2.state, wall=False, moving=[spec.arm(seq.second.arm).group],
                                  allowed=seq.second_goal.allowed + w2.contact_allowances())  # fmt: skip
        found, any_ik = solve_goal(self.ik, w2, seq.second_goal, b_chk, k=1)
        if not found:
            why = "collides in every IK solution" if any_ik else "has no IK solution"
            self.diags.append(
                Diagnostic(
                    seq.second.span, f"{seq.second.describe()}: after the {seq.first.arm} arm went first and retreated, its goal {why}"
                )
            )
            return StepPrediction(step, decision, chosen, False)
        ok = True
        for problem in (
            apply_op(spec, self.scene, self.kin, self.world, seq.first, seq.first_q),
            _move_arm(spec, self.world, seq.first.arm, seq.retreat_q),
            apply_op(spec, self.scene, self.kin, self.world, seq.second, found[0]),
        ):
            if problem:
                ok = False
                self.diags.append(Diagnostic(step.span, problem))
        return StepPrediction(step, decision, {seq.first.arm: seq.first_q, seq.second.arm: found[0]}, ok, retreat=seq.retreat_q)


def coupled_decision(c: Coupled, forced: Strategy | None) -> Decision:
    """A coupled step runs as one 14-DOF motion whatever the setting says: its arms meet on one object."""
    reason = c.reason
    if forced is not None and forced is not Strategy.JOINT:
        reason += f"; --strategy {forced} does not apply: both arms act on one object"
    return Decision(Strategy.JOINT, reason)


def predict_coupled(
    planner: CoupledPlanner, world: World, step: Step, diags: list[Diagnostic], forced: Strategy | None, then=None
) -> StepPrediction:
    """A hand-over or two-handed step, validated like the run will do it; the world follows it."""
    from executor.coupled import CoupledError, coupled_kind
    from executor.coupled import apply as apply_coupled

    spec, scene = planner.spec, planner.scene
    kind = coupled_kind(step)
    obj = step.ops[0].object
    need = [o.arm for o in step.ops if o.kind in (OpKind.GIVE, OpKind.PLACE_BOTH)]
    missing = [a for a in need if world.state.held_by(a) != obj]
    if missing:  # what should have put it in the hand failed (reported there)
        _assume_coupled(spec, scene, planner.kin, world, step)
        return StepPrediction(step, Decision(Strategy.JOINT, f"not predicted: the {missing[0]} hand will not hold {obj}"), {}, False)
    place = next((o for o in step.ops if o.kind is OpKind.PLACE_BOTH), None)
    problem = placement_problem(scene, world.state, place) if place is not None else None
    if problem:  # 20.5: the target is judged as a one-handed place's is, before any planning
        diags.append(Diagnostic(step.span, f"{step.describe()}: {problem}"))
        _assume_coupled(spec, scene, planner.kin, world, step)
        return StepPrediction(step, Decision(Strategy.JOINT, f"not feasible: {problem}"), {}, False)
    try:
        c = planner.plan(world, step, then)
    except CoupledError as exc:
        hint = exc.hint or {
            "grab_both": "move the object nearer the robot, between the arms",
            "place_both": "choose a target nearer the robot, or clear the way",
        }.get(kind, "")
        diags.append(Diagnostic(step.span, f"{step.describe()}: {exc}", hint))
        _assume_coupled(spec, scene, planner.kin, world, step)
        return StepPrediction(step, Decision(Strategy.JOINT, f"not feasible: {exc}"), {}, False)
    apply_coupled(spec, scene, planner.kin, world, c)
    return StepPrediction(step, coupled_decision(c, forced), dict(c.goal), True, coupled=c)


def _assume_coupled(spec, scene, kin, world: World, step: Step) -> None:
    """As if a coupled step that failed validation had succeeded (issue 10.11)."""
    obj = step.ops[0].object
    for o in step.ops:
        if o.kind is OpKind.GIVE and o.arm in world.state.attachments:
            att = world.state.attachments.pop(o.arm)
            world.released[o.arm] = obj
            take = next(t for t in step.ops if t.kind is OpKind.TAKE)
            world.state.attachments[take.arm] = Attachment(obj, take.arm, att.tcp_T_object)
        elif o.kind is OpKind.GRAB_BOTH:
            world.state.attachments[o.arm] = Attachment(
                obj, o.arm, tcp_T_object(kin.tcp_pose(world.q, o.arm), world.state.objects[obj].to_se3())
            )
        elif o.kind is OpKind.PLACE_BOTH and o.arm in world.state.attachments:
            world.state.attachments.pop(o.arm)
            world.state.objects[obj] = target_pose(o, scene, world.state)
            world.released[o.arm] = obj


def _once(diags: list[Diagnostic]) -> list[Diagnostic]:
    """One diagnostic per place and message: a loop's later iterations become a note of the first."""
    first: dict[tuple, int] = {}
    count: dict[tuple, int] = {}
    out: list[Diagnostic] = []
    for d in diags:
        key = (d.span, d.message)
        if key in first:
            count[key] += 1
            continue
        first[key], count[key] = len(out), 0
        out.append(d)
    for key, k in first.items():
        if count[key]:
            n = count[key]
            out[k] = dataclasses.replace(
                out[k], notes=(*out[k].notes, f"the same in {n} more iteration{'s' if n > 1 else ''} of this loop")
            )
    return out


def _move_arm(spec: RobotSpec, world: World, side: str, arm_q: np.ndarray) -> None:
    """The arm moves on; what it let go of last stays noted (as in the run's retreat)."""
    world.q[spec.indices(spec.arm(side).group)] = arm_q

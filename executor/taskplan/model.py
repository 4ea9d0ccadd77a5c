"""The cost model of a goal, from our own parts (issue 23.2).

Per arm and object: the grasp -- collision-free IK with the robot's grasp set in the world
at the start; per arm, object and target: the place -- IK with that grasp, carrying the
object. A job is one object taken by one arm to one target: its transit (the arm's start
configuration to the grasp) and transfer (grasp to place) durations are the timing's
rest-to-rest bound over the straight joint-space segments (executor.bench.motion's
``rest_to_rest_s``) times the robot's ``motion_over_bound`` (its profile: what our timing
spends above that bound on its tasks, `bench motion` -- Justin 1.43, the dual Panda 1.15). Two jobs, one per arm, may share a
synchronous step when both targets lie outside the shared band (the classifier's parallel)
or when the two goal configurations together are collision-free (joint); otherwise their
step is sequential and takes the sum.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from executor.goals import ArmGoal
from executor.predict import CheckerCache, solve_goal
from executor.regions import regions_for
from executor.taskplan.goal import Goal, Target
from executor.world import World
from planners.timing import rest_to_rest_s
from robots.grasping import hand_grasp_poses, place_poses, tcp_T_object
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.spec import RobotSpec, load_robot
from robots.world import Attachment

MISSES_BEFORE_SKIP = 1


@dataclass
class Job:
    """One object taken by one arm to one target."""

    obj: str
    arm: str
    target: Target
    q_grasp: np.ndarray  # the arm's joints at the grasp
    q_place: np.ndarray  # ... and at the place
    transit_s: float  # from the arm's start configuration (the model's sequence-free estimate)
    transfer_s: float
    grasp_y: float  # TCP y at the grasp and at the place [m] (the classifier's test)
    place_y: float

    @property
    def duration_s(self) -> float:
        return self.transit_s + self.transfer_s

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.obj, self.arm, self.target.label)


@dataclass
class Model:
    goal: Goal
    spec: RobotSpec
    jobs: list[Job]
    unreachable: dict[str, str]  # object -> why no arm takes it anywhere
    q0: np.ndarray
    regions: object
    checks: CheckerCache
    kin: Kinematics
    relays: list = field(default_factory=list)  # executor.taskplan.relay.Relay: objects both arms take in turn

    def step_s(self, left: Job | None, right: Job | None, phase: str) -> tuple[float, str]:
        """The predicted duration of one synchronous step (``phase`` grab or place) of two jobs,
        and its strategy."""
        d = {j.arm: (j.transit_s if phase == "grab" else j.transfer_s) for j in (left, right) if j is not None}
        if len(d) < 2:
            return sum(d.values()), "single"
        strategy = self.strategy(left, right, phase)
        return (max(d.values()) if strategy != "sequential" else sum(d.values())), strategy

    def strategy(self, left: Job, right: Job, phase: str, start_y: dict[str, float] | None = None) -> str:
        """The classifier's choice (fig. 5.9) for the pair's step: parallel where both arms'
        starts and goals lie outside the shared band, else joint where the two goal
        configurations are free together, else sequential. ``start_y``: where each TCP stands
        before the step (default: the pair's own poses: the grasp before the place)."""
        r = self.regions
        ys = {}
        for j in (left, right):
            goal = j.grasp_y if phase == "grab" else j.place_y
            start = start_y[j.arm] if start_y else (j.grasp_y if phase == "place" else goal)
            ys[j.arm] = (start, goal)
        radius = {j.arm: (0.0 if phase == "grab" else self.goal.scene.object(j.obj).type.footprint_radius) for j in (left, right)}
        if all(r.disjoint(side, y, radius[side]) for side, pair in ys.items() for y in pair):
            return "parallel"
        return "joint" if self.combined_free(left, right, phase) else "sequential"

    def ends_in_band(self, job: Job) -> bool:
        """The empty hand stands inside the shared band after the job's place: the step after it
        cannot be parallel (a place in the band only with the object's footprint leaves it outside)."""
        return not self.regions.disjoint(job.arm, job.place_y, 0.0)

    def in_band(self, job: Job) -> bool:
        """The job's grasp or place lies in the shared band: its steps cannot be parallel."""
        radius = self.goal.scene.object(job.obj).type.footprint_radius
        return not (self.regions.disjoint(job.arm, job.grasp_y, 0.0) and self.regions.disjoint(job.arm, job.place_y, radius))

    def combined_free(self, left: Job, right: Job, phase: str) -> bool:
        """Both arms at their goal configurations of that phase, together collision-free."""
        spec, scene = self.spec, self.goal.scene
        if left.obj == right.obj:
            return False
        w = World(spec, scene, self.q0)
        q = w.q.copy()
        for j in (left, right):
            q[spec.indices(spec.arm(j.arm).group)] = j.q_grasp if phase == "grab" else j.q_place
        if phase == "place":
            for j in (left, right):  # (the checker keeps them where they stood at the start, away from the targets)
                w.state.objects.pop(j.obj, None)
            gone = frozenset({left.target.occupant, right.target.occupant} - {None, left.obj, right.obj})  # they have left the targets by then
            chk = self.checks.get(w.state, wall=False, moving=list(spec.arm_groups), allowed=(), ignore=gone)
        else:
            chk = self.checks.get(w.state, wall=False, moving=list(spec.arm_groups), allowed=((left.obj, "left"), (right.obj, "right")))
        return bool(chk.is_free(q))


def build(goal: Goal, relay: str = "auto") -> Model:
    """Every feasible job of the goal's objects and targets, and for an object that must change
    sides the hand-overs and put-downs that bring it across (executor/taskplan/relay.py).
    ``relay``: auto (every way), crossing (one arm alone: no relays), handover or put-down (only
    that way: the crossing jobs of such objects are left out)."""
    scene = goal.scene
    spec = goal.spec or load_robot(scene.robot)
    q0 = spec.configuration(goal.start or scene.start)
    kin = Kinematics.shared(spec)
    ik = {s: IKSolver(spec, s) for s in spec.arms}
    checks = CheckerCache(spec, scene)
    regions = regions_for(spec, scene)
    targets: dict[str, list[Target]] = {o: [t] for o, t in goal.place.items()}
    for slots, objs in goal.fill:
        for o in objs:
            targets.setdefault(o, []).extend(slots)
    jobs: list[Job] = []
    unreachable: dict[str, str] = {}
    # a target an arm could not put an object of a type at, it will not put another of that
    # type at either (the place poses turn the object about z in steps; the grasp differs per object)
    misses: dict[tuple[str, str, str], int] = {}
    # Where an arm comes from when it grasps: the place of a job before (validation chooses the
    # IK solution nearest the arm's current configuration); the first place each arm found
    # stands for them all, the start until then
    ref = {side: q0.copy() for side in spec.arms}
    move_s = mover(spec)
    grasps: dict[tuple[str, str], tuple] = {}  # (object, arm) -> its grasp (the relays start with it too)
    for obj in goal.objects:
        found = False
        for side in spec.arms:
            grasp = grasps[obj, side] = _grasp(spec, scene, kin, ik, checks, q0, ref[side], obj, side)
            if grasp is None:
                continue
            q_full, X = grasp
            idx = spec.indices(spec.arm(side).group)
            for target in targets[obj]:
                miss = (side, scene.object(obj).type.name, target.label)
                if misses.get(miss, 0) >= MISSES_BEFORE_SKIP:
                    continue
                q_place = _place(spec, scene, ik, checks, q_full, obj, side, X, target)
                if q_place is None:
                    misses[miss] = misses.get(miss, 0) + 1
                    continue
                qp_full = q_full.copy()
                qp_full[idx] = q_place
                if not any(j.arm == side for j in jobs):
                    ref[side] = qp_full
                found = True
                jobs.append(Job(obj, side, target, q_full[idx].copy(), q_place, move_s(side, ref[side][idx], q_full[idx]),
                                move_s(side, q_full[idx], q_place),
                                float(kin.tcp_pose(q_full, side).translation[1]), float(kin.tcp_pose(qp_full, side).translation[1])))  # fmt: skip
        if not found:
            unreachable[obj] = _unreachable(obj, targets[obj], grasps)
    model = Model(goal, spec, jobs, unreachable, q0, regions, checks, kin)
    if relay != "crossing":
        _add_relays(model, targets, grasps, ik, ref, relay)
    return model


def _unreachable(obj: str, targets: list[Target], grasps: dict) -> str:
    """Why no job takes ``obj``: no arm grasps it where it stands (``grasps``: (object, arm) ->
    its grasp or None), or the arms that do put it at none of its ``targets``."""
    grasping = [side for (o, side), g in grasps.items() if o == obj and g is not None]
    if not grasping:
        return "no arm can grasp it where it stands (every grasp out of reach or in collision)"
    where = targets[0].label
    if len(targets) > 1:
        where = f"any of its {len(targets)} targets ({', '.join(t.label for t in targets[:3])}{', …' if len(targets) > 3 else ''})"
    arms = "the " + grasping[0] + " arm grasps" if len(grasping) == 1 else "both arms grasp"
    return f"{arms} it where it stands, but cannot put it at {where} (out of reach or in collision with it in the hand)"


def _add_relays(model: Model, targets: dict[str, list[Target]], grasps: dict, ik, ref, relay: str) -> None:
    """Hand-overs and put-downs for each object that stands on one arm's side and has no target
    but across: none of its jobs stays on its side."""
    from executor.taskplan import relay as R

    goal, spec = model.goal, model.spec
    ctx = R.Parts(spec, goal.scene, goal, model.kin, ik, model.checks, model.q0, ref, mover(spec), grasps)
    kinds = R.KINDS if relay == "auto" else (relay,)
    # every object that has to change sides; every one that could, where the jobs alone leave a
    # target uncovered (e.g. more slots only the right arm reaches than cubes it can take)
    every = not _coverable(goal, model.jobs)
    for obj in goal.objects:
        got = R.sides(model.regions, goal.scene, obj, targets[obj])
        if got is None:
            continue
        giver, across = got
        labels = {t.label for t in across}
        if not every and any(j.obj == obj and j.target.label not in labels for j in model.jobs):
            continue  # it can stay on its side
        found = R.relays(ctx, obj, giver, across, kinds)
        if relay != "auto":  # only that way: not carried across by one arm
            model.jobs = [j for j in model.jobs if not (j.obj == obj and j.target.label in labels)]
        model.relays += found
        if found:
            model.unreachable.pop(obj, None)
        elif not any(j.obj == obj for j in model.jobs):
            model.unreachable[obj] = (_unreachable(obj, targets[obj], grasps)
                                      + ("" if relay == "auto" else f", and no {relay} brings it across"))  # fmt: skip
    for rl in model.relays:  # what each was weighed against (the script's comment says it)
        rl.others = {o.how: o.duration_s for o in model.relays if (o.obj, o.target.label) == (rl.obj, rl.target.label) and o is not rl}
        rl.others.update({f"{j.arm} arm crossing": j.duration_s for j in model.jobs if (j.obj, j.target.label) == (rl.obj, rl.target.label)})
        rl.forced = relay != "auto"


def restricted(model: Model, way: str) -> Model:
    """The model with every object that changes sides going only ``way`` (crossing: no relays;
    handover, put-down: only those, and none of those objects carried across by one arm)."""
    across = {(rl.obj, rl.target.label) for rl in model.relays}
    if way == "crossing":
        return dataclasses.replace(model, relays=[])
    return dataclasses.replace(model, relays=[rl for rl in model.relays if rl.how == way],
                               jobs=[j for j in model.jobs if (j.obj, j.target.label) not in across])  # fmt: skip


def _coverable(goal: Goal, jobs) -> bool:
    """Whether the jobs can cover every target with different objects (every `place` object only its own target)."""
    ways = [(j.obj, j.target.label) for j in jobs if j.obj not in goal.place or goal.place[j.obj].label == j.target.label]
    return Cover(ways, {t.label for t in goal.all_targets()}).owner is not None


class Cover:
    """A matching of ``targets`` to different objects over ``ways`` (object, target): augmenting
    paths; ``owner`` None where none covers them all. The baseline keeps it while it takes jobs:
    ``take`` commits one only where every target left keeps an object."""

    def __init__(self, ways: list[tuple[str, str]], targets: set[str]) -> None:
        self.options: dict[str, list[str]] = {}
        for o, t in ways:
            self.options.setdefault(t, []).append(o)
        self.gone: set[str] = set()  # objects taken
        owner: dict[str, str] = {}  # object -> the target it covers
        self.owner = owner if all(self._augment(t, owner, set()) for t in sorted(targets)) else None

    def _augment(self, t: str, owner: dict, seen: set) -> bool:
        for o in self.options.get(t, []):
            if o not in seen and o not in self.gone:
                seen.add(o)
                if o not in owner or self._augment(owner[o], owner, seen):
                    owner[o] = t
                    return True
        return False

    def take(self, obj: str, t: str) -> bool:
        owner = {o: tt for o, tt in self.owner.items() if tt != t}  # t is filled now
        before = owner.pop(obj, None)
        self.gone.add(obj)
        if before is not None and not self._augment(before, owner, set()):  # obj covered another target: it needs another object
            self.gone.discard(obj)
            return False
        self.owner = owner
        return True


def mover(spec: RobotSpec):
    """move_s(side, from, to): the model's duration of one straight arm motion."""
    idx = {s: spec.indices(spec.arm(s).group) for s in spec.arms}

    def move_s(side: str, frm: np.ndarray, to: np.ndarray) -> float:
        return spec.motion_over_bound * rest_to_rest_s(to - frm, spec.velocity[idx[side]], spec.acceleration[idx[side]])

    return move_s


def _grasp(spec, scene, kin, ik, checks, q0, near, obj: str, side: str, at=None):
    """The arm's grasp of ``obj`` in the world at the start (``at``: the object standing there
    instead), the IK solution nearest ``near`` (the whole joint vector), and the object in the TCP frame."""
    w = World(spec, scene, q0)
    idx = spec.indices(spec.arm(side).group)
    w.q[idx] = near[idx]
    o = scene.object(obj)
    if at is not None:
        w.state.objects[obj] = at
    goal = ArmGoal(side, hand_grasp_poses(spec, o, w.state.objects[obj]), allowed=((obj, side),))
    chk = checks.get(w.state, wall=False, moving=[spec.arm(side).group], allowed=goal.allowed)
    sols, _ = solve_goal(ik, w, goal, chk, reach=False)  # the model needs no message
    if not sols:
        return None
    q = w.q.copy()
    q[spec.indices(spec.arm(side).group)] = sols[0]
    return q, tcp_T_object(kin.tcp_pose(q, side), w.state.objects[obj].to_se3())


def _place(spec, scene, ik, checks, q_full, obj: str, side: str, X, target: Target):
    """The arm's configuration putting ``obj`` (held with ``X``) at ``target``, or None."""
    w = World(spec, scene, q_full)
    w.state.attachments[side] = Attachment(obj, side, X)
    gone = frozenset({target.occupant} - {None, obj})  # it has left the target by then (unless it is obj, which is carried)
    goal = ArmGoal(side, place_poses(scene.object(obj), X, target.pose), carried=obj)
    chk = checks.get(w.state, wall=False, moving=[spec.arm(side).group], allowed=(), ignore=gone)
    sols, _ = solve_goal(ik, w, goal, chk, reach=False)  # the model needs no message
    return sols[0] if sols else None


def longer_arm_s(jobs: list[Job]) -> float:
    """max(sum over the left jobs, sum over the right jobs): no schedule of these jobs is shorter."""
    return max(sum(j.duration_s for j in jobs if j.arm == s) for s in ("left", "right")) if jobs else 0.0

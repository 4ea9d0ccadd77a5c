"""Sequential dispatch (thesis 5.2.2, fig. 5.8): one arm after the other, planned at once.

The arm whose TCP travels less goes first (or the one validation found must: the other's goal
is free only once it has left). Its goal configuration and its retreat out of the shared band
are fixed before planning; the second arm plans -- at the same time, in the other worker -- in
a world where the first arm stands at its retreat and the first arm's object lies *virtually*
where it will be. Execution: first arm, its effect, its retreat, then the second arm and its
effect; the second sets off while the first retreats where the two motions together are free.
"""

from __future__ import annotations

import dataclasses

from dsl.graph import Step
from executor.errors import StepFailed
from executor.goals import ArmGoal
from executor.predict import SequentialPlan, sequential_plan
from executor.report import StepReport
from executor.strategies import Apply, Move
from executor.strategies.context import StepContext
from planners.motion import MotionPlanner
from robots.collision import CollisionChecker


def plan(ctx: StepContext, step: Step, goals, rep: StepReport) -> list:
    sols = ctx.ik_solutions
    planned = ctx.planned.get(step.index)
    seq = sequential_plan(ctx.spec, ctx.scene, ctx.kin, ctx.ik, ctx.regions, ctx.start_q, ctx.world, step, goals, sols,
                          first=planned.first if planned is not None else None)  # fmt: skip
    if seq is None:
        first = min(step.ops, key=lambda o: not sols.get(o.arm))
        raise StepFailed(f"{first.describe()}: no collision-free goal configuration")
    a, b = seq.first, seq.second
    deadline = ctx.deadline(step)
    # arm A to its goal (worker A) and arm B in the virtual world (worker B), at once
    req_a = ctx.request((ctx.spec.arm(a.arm).group,), [dataclasses.replace(goals[a.arm], poses=(), configuration=seq.first_q)],
                        wall=False, seed=ctx.seed(step, 3), deadline=deadline, allowed=ctx.world.contact_allowances())  # fmt: skip
    req_b = ctx.request((ctx.spec.arm(b.arm).group,), [_second_goal(ctx, step, goals, seq)], wall=False, seed=ctx.seed(step, 4),
                        deadline=deadline, allowed=seq.second_world.contact_allowances(), world=seq.second_world)  # fmt: skip
    res = ctx.plan({a.arm: req_a, b.arm: req_b})
    ra, rb, plan_b = res[a.arm], res[b.arm], ctx.elapsed[b.arm]
    plan_a = ctx.elapsed[a.arm]
    # then arm A's retreat, in its world after its operation
    req_r = ctx.request((ctx.spec.arm(a.arm).group,), [ArmGoal(a.arm, configuration=seq.retreat_q, carried=seq.retreat_goal.carried)],
                        wall=False, seed=ctx.seed(step, 5), deadline=deadline, allowed=seq.retreat_allowed, world=seq.plan_world)  # fmt: skip
    rr, plan_r = ctx.plan_one(a.arm, req_r, f"{a.arm} retreat")
    rep.planning_s_by_arm = {a.arm: plan_a + plan_r, b.arm: plan_b}
    rep.planning_s = max(plan_a + plan_r, plan_b)
    rep.reason += f"; {a.arm} arm first (shorter reach), then retreats to y = {ctx.tcp_y(seq.retreat_q, a.arm):+.2f} m"
    # while one arm moves, the other may rest against the object it is about to take or has
    # just let go of. B sets off while A retreats when the two motions together are free
    # (checked here with the planning padding, then by the simulator): B was planned against A
    # at its retreat, not against A on its way there.
    allowed = req_a.allowed + req_b.allowed + req_r.allowed
    together = rr.trajectory.merge(rb.trajectory)
    free = _free_together(ctx, seq.plan_world, together, allowed)
    if not free and req_b.searches > 1 and rb.searches > 1:
        # B's shortest of its searches crosses A's retreat: its first path (the same search
        # again) may not -- run at once, the pair is over sooner than one after the other
        try:
            first, plan_f = ctx.plan_one(b.arm, dataclasses.replace(req_b, searches=1), f"{b.arm} (its first path)")
        except StepFailed:
            first = None
        if first is not None:
            rep.planning_s_by_arm[b.arm] += plan_f
            rep.planning_s = max(rep.planning_s_by_arm.values())
            merged = rr.trajectory.merge(first.trajectory)
            if merged.duration < rr.trajectory.duration + rb.trajectory.duration and _free_together(ctx, seq.plan_world, merged, allowed):
                rb, together, free = first, merged, True
    rep.path_length_rad = ra.path_length_rad + rr.path_length_rad + rb.path_length_rad
    rep.add_paths(ra, rr, rb)
    rep.collision_checks = ra.collision_checks + rr.collision_checks + rb.collision_checks
    if free:
        rep.reason += f"; the {b.arm} arm sets off while the {a.arm} arm retreats (checked together)"
        last = [Move(together, allowed)]
    else:
        last = [Move(rr.trajectory, allowed), Move(rb.trajectory, allowed)]
    return [Move(ra.trajectory, allowed), Apply(a), *last, Apply(b)]


def _second_goal(ctx: StepContext, step: Step, goals, seq: SequentialPlan) -> ArmGoal:
    """The second arm's goal: where validation put it, where it has a configuration."""
    pred, b = ctx.predictions.get(step.index), seq.second
    if pred is not None and pred.ok and b.arm in pred.goals and goals[b.arm].configuration is not None:
        return dataclasses.replace(seq.second_goal, poses=(), configuration=pred.goals[b.arm])
    return seq.second_goal


def _free_together(ctx: StepContext, world, traj, allowed) -> bool:
    """Is the two-arm motion collision-free in ``world`` at the planning resolution (planning padding)?"""
    spec = ctx.spec
    chk = CollisionChecker(spec, ctx.scene, world.state, wall=False, moving=[spec.arm(s).group for s in spec.arms], allowed=allowed)
    idx = [spec.joint_index(j) for j in traj.joint_names]
    q = world.q.copy()

    def free(x):
        q[idx] = x
        return chk.is_free(q)

    return MotionPlanner.trajectory_collision(traj, free, ctx.settings.resolution_rad) is None

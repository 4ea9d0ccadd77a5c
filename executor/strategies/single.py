"""One arm moves, the other stands still: one plan on that arm's worker."""

from __future__ import annotations

from dsl.graph import Op, Step
from executor.goals import ArmGoal
from executor.report import StepReport
from executor.strategies import Apply, Move
from executor.strategies.context import StepContext


def plan(ctx: StepContext, step: Step, op: Op, goal: ArmGoal, rep: StepReport) -> list:
    side = op.arm
    req = ctx.request((ctx.spec.arm(side).group,), [goal], wall=False, seed=ctx.seed(step, 0), deadline=ctx.deadline(step),
                      allowed=ctx.world.contact_allowances())  # fmt: skip
    r, elapsed = ctx.plan_one(side, req)
    rep.planning_s, rep.planning_s_by_arm = elapsed, {side: elapsed}
    rep.path_length_rad, rep.collision_checks = r.path_length_rad, r.collision_checks
    rep.add_paths(r)
    return [Move(r.trajectory, req.allowed), Apply(op), *(Apply(o) for o in step.ops if o is not op)]

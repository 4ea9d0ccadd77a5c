"""Thesis 5.2.1: one 14-DOF plan for both arms, without the wall (on the left arm's worker)."""

from __future__ import annotations

from dsl.graph import Step
from executor.report import StepReport
from executor.strategies import Apply, Move
from executor.strategies.context import StepContext


def plan(ctx: StepContext, step: Step, goals, rep: StepReport) -> list:
    req = ctx.request(ctx.spec.arm_groups, [goals["left"], goals["right"]], wall=False, seed=ctx.seed(step, 2),
                      deadline=ctx.deadline(step), allowed=ctx.world.contact_allowances())  # fmt: skip
    r, elapsed = ctx.plan_one("left", req, "14-DOF")
    rep.planning_s, rep.planning_s_by_arm = elapsed, {"both": elapsed}
    rep.path_length_rad, rep.collision_checks = r.path_length_rad, r.collision_checks
    rep.add_paths(r)
    return [Move(r.trajectory, req.allowed), *(Apply(o) for o in step.ops)]

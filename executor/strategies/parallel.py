"""Thesis 5.1-5.2.1: both arms planned at once, each in its own worker and world, kept apart
by the virtual wall; the two trajectories merged into one 14-DOF motion."""

from __future__ import annotations

from dsl.graph import Step
from executor.report import StepReport
from executor.strategies import Apply, Move
from executor.strategies.context import StepContext


def plan(ctx: StepContext, step: Step, goals, rep: StepReport) -> list:
    deadline, allowed = ctx.deadline(step), ctx.world.contact_allowances()
    reqs = {
        s: ctx.request((ctx.spec.arm(s).group,), [goals[s]], wall=True, seed=ctx.seed(step, k), deadline=deadline, allowed=allowed)
        for k, s in enumerate(("left", "right"))
    }
    res = ctx.plan(reqs)
    rep.planning_s_by_arm = dict(ctx.elapsed)
    rep.planning_s = max(rep.planning_s_by_arm.values())  # thesis 5.2.1.3: the slower arm
    (ta, tb), (ea, eb) = (ctx.started["left"], ctx.started["right"]), (ctx.elapsed["left"], ctx.elapsed["right"])
    rep.planner_overlap_s = max(0.0, min(ta + ea, tb + eb) - max(ta, tb))
    rl, rr = res["left"], res["right"]
    rep.path_length_rad = rl.path_length_rad + rr.path_length_rad
    rep.add_paths(rl, rr)
    rep.collision_checks = rl.collision_checks + rr.collision_checks
    merged = rl.trajectory.merge(rr.trajectory)
    return [Move(merged, reqs["left"].allowed + reqs["right"].allowed), *(Apply(o) for o in step.ops)]

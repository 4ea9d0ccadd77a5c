"""Both hands on one object (issue 12, executor/coupled.py): a hand-over, a two-handed grab, a carry.

The hand-over and the two-handed grab plan one 14-DOF motion to the configurations fixed by
the coupled planner (the hand-over also the giving arm's back-off, on the world after the
transfer); the carry is the closed-chain trajectory itself. Planning happens before anything
moves, so that plan-ahead and a failure leave the world as it was. A coupled step is joint by
construction, whatever the strategy setting says (the reason says so).
"""

from __future__ import annotations

import time

import numpy as np

from dsl.graph import Step
from executor.coupled import Coupled, CoupledError, carry_target, grasp_both, meet, release_both, transfer
from executor.errors import StepFailed
from executor.goals import ArmGoal
from executor.predict import coupled_decision
from executor.report import StepReport
from executor.strategies import Effect, Move
from executor.strategies.context import StepContext
from planners.timing import time_parameterize


def plan(ctx: StepContext, step: Step, rep: StepReport) -> list:
    world, planner = ctx.world, ctx.coupled_planner()
    t0 = time.perf_counter()
    try:
        c = planner.plan(world, step, carry_target(ctx.steps, step, ctx.scene, world.state))
    except CoupledError as exc:
        raise StepFailed(str(exc)) from None
    rep.strategy, rep.reason = "joint", coupled_decision(c, ctx.forced()).reason
    search_s = time.perf_counter() - t0
    if c.kind == "place_both":
        assert c.carry is not None
        rep.planning_s, rep.planning_s_by_arm = search_s, {"both": search_s}
        rep.path_length_rad = float(np.sum(np.linalg.norm(np.diff(c.carry.positions, axis=0), axis=1)))
        allowed = tuple((c.obj, s) for s in ctx.spec.arms) + world.contact_allowances()
        return [Move(c.carry, allowed), Effect(lambda w: release_both(ctx.spec, planner.kin, w, c), op=step.ops[0])]
    actions = _meet(ctx, step, c, rep, search_s)
    if c.kind == "handover" and c.back_off is not None:
        actions.append(_back_off(ctx, step, c, rep))
    rep.planning_s = sum(rep.planning_s_by_arm.values())
    return actions


def _meet(ctx: StepContext, step: Step, c: Coupled, rep: StepReport, search_s: float) -> list:
    """Both arms to the meeting (or grasp) configurations in one 14-DOF plan, then the effect."""
    spec, scene, planner = ctx.spec, ctx.scene, ctx.coupled_planner()
    touching = ((c.obj, c.receiver),) if c.kind == "handover" else tuple((c.obj, s) for s in spec.arms)
    ends = dict(c.goal) | ({c.receiver: c.close} if c.close is not None else {})  # a close hand-over: short of the grasp
    goals = [ArmGoal(s, configuration=ends[s], allowed=touching) for s in spec.arms]
    req = ctx.request(spec.arm_groups, goals, wall=False, seed=ctx.seed(step, 2), deadline=ctx.deadline(step),
                      allowed=ctx.world.contact_allowances())  # fmt: skip
    res, elapsed = ctx.plan_one("left", req, "14-DOF")
    rep.planning_s_by_arm = {"both": search_s + elapsed}
    rep.path_length_rad, rep.collision_checks = res.path_length_rad, res.collision_checks
    rep.add_paths(res)
    if c.kind == "grab_both":
        return [Move(res.trajectory, req.allowed), Effect(lambda w: grasp_both(spec, scene, planner.kin, w, c), op=step.ops[0])]
    moves = [Move(res.trajectory, req.allowed)]
    if c.close is not None:  # the receiving hand's last piece, straight to its grasp (checked by the coupled planner)
        moves.append(Move(_straight(ctx, c.receiver, c.close, c.goal[c.receiver]), req.allowed + touching))
        rep.path_length_rad += float(np.linalg.norm(c.goal[c.receiver] - c.close))
    return [*moves, Effect(lambda w: (meet(spec, w, c), transfer(spec, scene, planner.kin, w, c)), "transfer")]


def _straight(ctx: StepContext, side: str, a: np.ndarray, b: np.ndarray):
    """One arm's straight joint-space piece from ``a`` to ``b``, timed from rest to rest."""
    spec = ctx.spec
    idx = spec.indices(spec.arm(side).group)
    names = tuple(spec.joint_names[i] for i in idx)
    return time_parameterize(np.array([a, b]), names, spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx])


def _back_off(ctx: StepContext, step: Step, c: Coupled, rep: StepReport) -> Move:
    """The giving arm's back-off, planned in its world once the object has changed hands (a
    close hand-over's: the straight piece the coupled planner checked)."""
    spec, planner = ctx.spec, ctx.coupled_planner()
    after = ctx.world.fork()
    meet(spec, after, c)
    transfer(spec, ctx.scene, planner.kin, after, c)
    if c.close is not None:
        rep.path_length_rad += float(np.linalg.norm(c.back_off - c.goal[c.giver]))
        return Move(_straight(ctx, c.giver, c.goal[c.giver], c.back_off), ((c.obj, c.giver), *after.contact_allowances()))
    back = ArmGoal(c.giver, configuration=c.back_off, allowed=((c.obj, c.giver),))
    req = ctx.request((spec.arm(c.giver).group,), [back], wall=False, seed=ctx.seed(step, 3), deadline=ctx.deadline(step),
                      allowed=after.contact_allowances(), world=after)  # fmt: skip
    res, elapsed = ctx.plan_one(c.giver, req)
    rep.planning_s_by_arm[c.giver] = elapsed
    rep.path_length_rad += res.path_length_rad
    rep.collision_checks += res.collision_checks
    rep.add_paths(res)
    return Move(res.trajectory, req.allowed)

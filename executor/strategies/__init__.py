"""The strategies of a step, one module each behind one small interface (issue 20.18).

``plan_step(ctx, step, goals, rep) -> list[Action]`` plans one step on ``ctx.world`` (the
master world, or the one a step will leave when it is planned ahead) and returns what to do
-- motions to execute and effects to apply, in order -- after filling the step report's
planning fields (strategy, reason, planning times, paths). Nothing moves here: the runner
executes the actions on a simulator (executor/simulator.py), so a second simulator plugs in
beside the kinematic one without touching a strategy.

* hands only, one arm (:mod:`.single`), two arms in parallel (:mod:`.parallel`), jointly
  (:mod:`.joint`) or one after the other (:mod:`.sequential`), both hands on one object
  (:mod:`.coupled`);
* a two-arm step runs with the strategy validation predicted (issue 10.8); one the classifier
  chose gives way to sequential where it cannot be planned, and the report says so; one the
  user forced is kept, and the step fails with the reason (issue 10.7).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from dsl.graph import Op, OpKind, Step
from executor.classify import Strategy
from executor.errors import StepFailed
from executor.goals import ArmGoal
from executor.report import StepReport
from executor.strategies.context import StepContext
from executor.world import World, apply_op
from planners.trajectory import Trajectory


@dataclass(frozen=True)
class Move:
    """Execute a timed motion; ``allowed``: the contacts it may make (object, side)."""

    trajectory: Trajectory
    allowed: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class Apply:
    """Apply an operation's effect on the world (grab attaches, place puts down, open, close)."""

    op: Op


@dataclass(frozen=True)
class Effect:
    """A coupled step's effect on the world (executor/coupled.py); ``label`` "transfer" marks a
    hand-over's; ``op``: the operation it ends (a physical simulator records a place's target)."""

    apply: Callable
    label: str | None = None
    op: Op | None = None


Action = Move | Apply | Effect


def plan_step(ctx: StepContext, step: Step, goals: dict[str, ArmGoal], rep: StepReport) -> list[Action]:
    from executor.strategies import coupled, single

    moving = [o for o in step.ops if goals[o.arm].moves]
    if step.coupled:  # a hand-over, a two-handed grab or carry
        return coupled.plan(ctx, step, rep)
    if not moving:
        rep.strategy, rep.reason = str(Strategy.HAND), "hands only"
        return [Apply(o) for o in step.ops]
    if len(moving) == 1:
        rep.strategy, rep.reason = str(Strategy.SINGLE), f"one arm ({moving[0].arm}) moves"
        return single.plan(ctx, step, moving[0], goals[moving[0].arm], rep)
    return _two_arm(ctx, step, goals, rep)


def _two_arm(ctx: StepContext, step: Step, goals: dict[str, ArmGoal], rep: StepReport) -> list[Action]:
    """The validated strategy, planned; escalated to sequential where the classifier's choice fails."""
    from executor.strategies import joint, parallel, sequential

    live = ctx.decide(step, goals)  # also the IK solutions the sequential strategy starts from
    decision = ctx.planned.get(step.index, live)
    rep.strategy, rep.reason = str(decision.strategy), decision.reason
    if live.strategy is not decision.strategy:
        rep.message = f"validated as {decision.strategy}; on the world as executed the classifier would say {live.strategy}"
    if decision.strategy in (Strategy.PARALLEL, Strategy.JOINT):
        plan = parallel.plan if decision.strategy is Strategy.PARALLEL else joint.plan
        try:
            return plan(ctx, step, goals, rep)
        except StepFailed as exc:
            if decision.forced:
                raise StepFailed(f"{decision.strategy} (forced) could not be planned: {exc}", exc.collisions) from None
            what = "parallel" if decision.strategy is Strategy.PARALLEL else "14-DOF"
            rep.escalated_from = str(decision.strategy)
            rep.message = f"{what} planning failed ({exc}): planned sequentially instead"
            rep.reason = f"{rep.reason}; {rep.message}"
    rep.strategy = str(Strategy.SEQUENTIAL)
    return sequential.plan(ctx, step, goals, rep)


def apply_action(ctx: StepContext, world: World, act: Action) -> str | None:
    """An action's effect on ``world`` (a motion: its end configuration); an ``open`` that would
    drop what the hand holds says so (the runner fails the step; plan-ahead only follows)."""
    if isinstance(act, Move):
        world.q[[ctx.spec.joint_index(j) for j in act.trajectory.joint_names]] = act.trajectory.end
        return None
    if isinstance(act, Effect):
        act.apply(world)
        return None
    problem = apply_op(ctx.spec, ctx.scene, ctx.kin, world, act.op, None)
    return problem if act.op.kind is OpKind.OPEN else None

"""Sequential dispatch (thesis 5.2.2, fig. 5.8): one arm after the other, planned at once.

The arm whose TCP travels less goes first. Its goal configuration and its retreat out of
the shared band are fixed before planning; the second arm plans -- at the same time, in
the other worker -- in a world where the first arm stands at its retreat and the first
arm's object lies *virtually* where it will be. Execution: first arm, its effect, its
retreat, then the second arm and its effect.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from dsl.graph import Op, OpKind, Step
from executor.errors import StepFailed
from executor.goals import ArmGoal, arm_goal
from executor.predict import World, apply_op, solve_goal
from executor.report import StepReport
from executor.worker import plan_with_retry
from robots.collision import CollisionChecker

if TYPE_CHECKING:
    from executor.runner import Runner


def order(r: Runner, step: Step, goals) -> tuple[Op, Op]:
    """Which arm goes first: the one whose TCP travels less (ties: left)."""
    dist = {}
    for o in step.ops:
        start = r.kin.tcp_pose(r.world.q, o.arm).translation
        dist[o.arm] = abs(goals[o.arm].target_y(r.kin, r.world.q, r.spec) - start[1]) + 1e-3 * (o.arm == "right")
    first = min(dist, key=dist.get)
    a = step.op(first)
    b = step.op("right" if first == "left" else "left")
    return a, b  # type: ignore[return-value]


def run_sequential(r: Runner, step: Step, goals, rep: StepReport) -> None:
    a, b = order(r, step, goals)
    deadline = r._deadline(step)
    sols = getattr(r, "_ik_solutions", {}) or {}
    if not sols.get(a.arm):
        raise StepFailed(f"{a.describe()}: no collision-free goal configuration")
    # fix the first arm's goal, apply its effect, and find its retreat out of the band
    plan_world = World(r.spec, r.scene, r.world.q)
    plan_world.state = r.world.state.copy()
    plan_world.released = dict(r.world.released)
    a_goal_q = sols[a.arm][0]
    apply_op(r.spec, r.scene, r.kin, plan_world, a, a_goal_q)
    retreat_op = Op(-1, OpKind.RETREAT, a.arm, a.span)
    retreat_goal = arm_goal(retreat_op, r.spec, r.scene, plan_world.state, plan_world.q, r.start_q, r.kin, r.regions)
    retreat_allowed = plan_world.contact_allowances()
    chk = CollisionChecker(r.spec, r.scene, plan_world.state, wall=False, moving=[r.spec.arm(a.arm).group], allowed=retreat_allowed)
    retreat_q, _ = solve_goal(r.ik, plan_world, retreat_goal, chk, k=1)
    if not retreat_q:
        # no retreat pose: back to where the arm started the step
        retreat_q = [r.world.q[r.spec.indices(r.spec.arm(a.arm).group)].copy()]
    a_group = r.spec.arm(a.arm).group
    # the second arm's world: the first arm at its retreat, its object where it will be
    b_world = World(r.spec, r.scene, plan_world.q)
    b_world.state = plan_world.state.copy()
    b_world.released = {k: v for k, v in plan_world.released.items() if k != a.arm}
    b_world.q[r.spec.indices(a_group)] = retreat_q[0]
    b_goal = arm_goal(b, r.spec, r.scene, b_world.state, b_world.q, r.start_q, r.kin, r.regions)
    # plan: arm A to its goal (worker A), arm B in the virtual world (worker B), at once
    r.sync(a.arm)
    b_snapshot = b_world.snapshot()
    r.workers[b.arm].sync(b_snapshot)
    req_a = r._request(
        (a_group,),
        [dataclasses.replace(goals[a.arm], poses=(), configuration=a_goal_q)],
        wall=False,
        seed=r._seed(step, 3),
        deadline=deadline,
        allowed=r.world.contact_allowances(),
    )
    req_b = r._request(
        (r.spec.arm(b.arm).group,),
        [b_goal],
        wall=False,
        seed=r._seed(step, 4),
        deadline=deadline,
        allowed=b_world.contact_allowances(),
        world=b_world,
    )
    answers = r._plan_both({a.arm: req_a, b.arm: req_b})
    ra = r._check(answers[a.arm], a.arm)
    rb = r._check(answers[b.arm], b.arm)
    # then arm A's retreat, in its world after its operation
    r.workers[a.arm].sync(plan_world.snapshot())
    req_r = r._request(
        (a_group,),
        [ArmGoal(a.arm, configuration=retreat_q[0], carried=retreat_goal.carried)],
        wall=False,
        seed=r._seed(step, 5),
        deadline=deadline,
        allowed=retreat_allowed,
        world=plan_world,
    )
    ans_r = plan_with_retry(r.workers[a.arm], plan_world.snapshot(), req_r)
    rr = r._check(ans_r, f"{a.arm} retreat")
    plan_a = answers[a.arm].elapsed_s + ans_r.elapsed_s
    rep.planning_s_by_arm = {a.arm: plan_a, b.arm: answers[b.arm].elapsed_s}
    rep.planning_s = max(plan_a, answers[b.arm].elapsed_s)
    rep.path_length_rad = ra.path_length_rad + rr.path_length_rad + rb.path_length_rad
    rep.collision_checks = ra.collision_checks + rr.collision_checks + rb.collision_checks
    rep.reason += f"; {a.arm} arm first (shorter reach), then retreats to y = {float(r._tcp_y(retreat_q[0], a.arm)):+.2f} m"
    # execute: A, A's effect, A's retreat, B, B's effect; while one arm moves, the
    # other may rest against the object it is about to take or has just let go of
    allowed = req_a.allowed + req_b.allowed + req_r.allowed
    r._exec(ra.trajectory, allowed, rep)
    apply_op(r.spec, r.scene, r.kin, r.world, a, None)
    r._exec(rr.trajectory, allowed, rep)
    r._exec(rb.trajectory, allowed, rep)
    apply_op(r.spec, r.scene, r.kin, r.world, b, None)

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

from dsl.graph import Step
from executor.errors import StepFailed
from executor.goals import ArmGoal
from executor.predict import sequential_plan
from executor.report import StepReport

if TYPE_CHECKING:
    from executor.runner import Runner


def run_sequential(r: Runner, step: Step, goals, rep: StepReport) -> None:
    deadline = r._deadline(step)
    sols = getattr(r, "_ik_solutions", {}) or {}
    planned = r._planned.get(step.index)
    seq = sequential_plan(r.spec, r.scene, r.kin, r.ik, r.regions, r.start_q, r.world, step, goals, sols,
                          first=planned.first if planned is not None else None)  # fmt: skip
    if seq is None:
        first = min(step.ops, key=lambda o: not sols.get(o.arm))
        raise StepFailed(f"{first.describe()}: no collision-free goal configuration")
    a, b = seq.first, seq.second
    a_goal_q, retreat_q = seq.first_q, [seq.retreat_q]
    plan_world, b_world, retreat_goal, retreat_allowed = seq.plan_world, seq.second_world, seq.retreat_goal, seq.retreat_allowed
    a_group = r.spec.arm(a.arm).group
    b_goal = seq.second_goal
    pred = r._predictions.get(step.index)
    if pred is not None and pred.ok and b.arm in pred.goals and goals[b.arm].configuration is not None:
        b_goal = dataclasses.replace(b_goal, poses=(), configuration=pred.goals[b.arm])  # where validation put it
    # plan: arm A to its goal (worker A), arm B in the virtual world (worker B), at once
    r.sync(a.arm)
    r.sync(b.arm, state=b_world.snapshot())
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
    r.sync(a.arm, state=plan_world.snapshot())
    req_r = r._request(
        (a_group,),
        [ArmGoal(a.arm, configuration=retreat_q[0], carried=retreat_goal.carried)],
        wall=False,
        seed=r._seed(step, 5),
        deadline=deadline,
        allowed=retreat_allowed,
        world=plan_world,
    )
    ans_r = r.plan_one(a.arm, req_r, plan_world.snapshot())
    rr = r._check(ans_r, f"{a.arm} retreat")
    plan_a = answers[a.arm].elapsed_s + ans_r.elapsed_s
    rep.planning_s_by_arm = {a.arm: plan_a, b.arm: answers[b.arm].elapsed_s}
    rep.planning_s = max(plan_a, answers[b.arm].elapsed_s)
    rep.path_length_rad = ra.path_length_rad + rr.path_length_rad + rb.path_length_rad
    rep.add_paths(ra, rr, rb)
    rep.collision_checks = ra.collision_checks + rr.collision_checks + rb.collision_checks
    rep.reason += f"; {a.arm} arm first (shorter reach), then retreats to y = {float(r._tcp_y(retreat_q[0], a.arm)):+.2f} m"
    # execute: A, A's effect, A's retreat, B, B's effect; while one arm moves, the
    # other may rest against the object it is about to take or has just let go of.
    # B sets off while A retreats when the two motions together are free (checked here
    # with the planning padding, then by the simulator): B was planned against A at its
    # retreat, not against A on its way there.
    allowed = req_a.allowed + req_b.allowed + req_r.allowed
    together = rr.trajectory.merge(rb.trajectory)
    if _free_together(r, plan_world, together, allowed):
        rep.reason += f"; the {b.arm} arm sets off while the {a.arm} arm retreats (checked together)"
        last = [("move", together, allowed)]
    else:
        last = [("move", rr.trajectory, allowed), ("move", rb.trajectory, allowed)]
    r.perform(step, [("move", ra.trajectory, allowed), ("op", a), *last, ("op", b)], rep)


def _free_together(r: Runner, world, traj, allowed) -> bool:
    """Is the two-arm motion collision-free in ``world`` at the planning resolution (planning padding)?"""
    from planners.motion import MotionPlanner
    from robots.collision import CollisionChecker

    groups = [r.spec.arm(s).group for s in r.spec.arms]
    chk = CollisionChecker(r.spec, r.scene, world.state, wall=False, moving=groups, allowed=allowed)
    idx = [r.spec.joint_index(j) for j in traj.joint_names]
    q = world.q.copy()

    def free(x):
        q[idx] = x
        return chk.is_free(q)

    return MotionPlanner.trajectory_collision(traj, free, r.settings.resolution_rad) is None

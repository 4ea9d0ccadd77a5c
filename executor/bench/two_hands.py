"""``bench planning``'s rows for two hands on one object (issue 12): the hand-over and the tray carry.

Each run is a whole coupled step as the executor plans it, timed from the world before it:

* ``handover``: the left hand holds a cube grabbed at a random spot on the table's left half
  (seeded); the meeting-pose search (executor/coupled.py), the 14-DOF plan that brings both
  arms there and the giving arm's back-off plan.
* ``tray_carry``: the tray of tasks/scenes/tray.yaml to a random target on the table's far
  half (seeded position and yaw); the grasp-pair search (with the carry looked ahead), the
  14-DOF plan to the grasps and the closed-chain carry.

A run succeeds when every part is found within the case's deadline. There is no thesis figure:
the thesis planned neither (its chapter 2.2 names them as everyday bimanual tasks).
"""

from __future__ import annotations

import math
import time

import numpy as np

from dsl.ast import NO_SPAN
from dsl.graph import Op, OpKind
from executor.bench import percentile
from executor.coupled import CoupledError, CoupledPlanner, grasp_both, meet, transfer
from executor.goals import arm_goal
from executor.predict import CheckerCache, solve_goal
from executor.regions import regions_for
from executor.simulator import execute
from executor.world import World, apply_op
from planners.request import JointGoal
from robots.world import Pose


def _stats(
    runs: int, ok: int, plan_s: list[float], durations: list[float], lengths: list[float], statuses: dict, deadline_s: float
) -> dict:
    nan = float("nan")
    every = plan_s + [deadline_s] * (runs - ok)  # a failed run counted at its deadline (issue 20.16)
    return {
        "runs": runs,
        "success_rate": ok / runs if runs else nan,
        "median_plan_smooth_s": percentile(plan_s, 50),
        "median_all_runs_s": percentile(every, 50),
        "p95_plan_smooth_s": percentile(plan_s, 95),
        "max_plan_smooth_s": max(plan_s) if plan_s else nan,
        "median_smooth_s": nan,
        "p95_smooth_s": nan,
        "max_smooth_s": nan,
        "smoothing_share": nan,
        "median_path_length_rad": percentile(lengths, 50),
        "median_raw_waypoints": nan,
        "median_waypoints": nan,
        "median_duration_s": percentile(durations, 50),
        "straight_line_share": nan,
        "over_the_top_share": 0.0,
        "checks_per_s": nan,
        "_statuses": statuses,
    }


def _joint_request(make_req, ctx, case, world: World, goal_q: dict, allowed, seed: int):
    spec = ctx.spec
    goal = JointGoal((tuple(np.concatenate([goal_q[s] for s in spec.arms])),))
    return make_req(ctx, case, spec.arm_groups, world.q.copy(), goal, world.snapshot(), wall=False, allowed=allowed, seed=seed)


def handover_runs(ctx, case, args, bar, make_req) -> dict:
    spec = ctx.spec
    scene = ctx.scene(case.scene)
    planner = ctx.planners[case.scene]
    coupled = CoupledPlanner(spec, scene, CheckerCache(spec, scene))
    regions = regions_for(spec, scene)
    rng = np.random.default_rng(args.seed)
    ok, plan_s, durations, lengths, statuses = 0, [], [], [], {}
    for k in range(args.runs):
        world = _holding(spec, scene, coupled, regions, rng)
        t0 = time.perf_counter()
        try:
            c = coupled.handover(world, "cube_l1", "left", "right", None)
        except CoupledError:
            statuses["no meeting pose"] = statuses.get("no meeting pose", 0) + 1
            bar.advance(note=case.name)
            continue
        approach = planner.plan(
            _joint_request(make_req, ctx, case, world, c.goal, (*world.contact_allowances(), ("cube_l1", "right")), args.seed + k)
        )
        parts = [approach]
        if approach.solved and c.back_off is not None:
            after = world.fork()
            meet(spec, after, c)
            transfer(spec, scene, coupled.kin, after, c)
            back = make_req(ctx, case, (spec.arm("left").group,), after.q.copy(), JointGoal((tuple(c.back_off),)), after.snapshot(),
                            wall=False, allowed=after.contact_allowances(), seed=args.seed + k)  # fmt: skip
            parts.append(planner.plan(back))
        elapsed = time.perf_counter() - t0
        for r in parts:
            statuses[str(r.status)] = statuses.get(str(r.status), 0) + 1
        if all(r.solved for r in parts):
            ok += 1
            plan_s.append(elapsed)
            durations.append(sum(r.trajectory.duration for r in parts))
            lengths.append(sum(r.path_length_rad for r in parts))
        bar.advance(note=case.name)
    return _stats(args.runs, ok, plan_s, durations, lengths, statuses, case.deadline_s)


def _holding(spec, scene, coupled: CoupledPlanner, regions, rng) -> World:
    """The start of a hand-over run: cube_l1 put at a random reachable spot and grabbed by the left hand."""
    while True:
        world = World(spec, scene, spec.configuration(scene.start))
        x, y, yaw = rng.uniform(0.40, 0.65), rng.uniform(0.20, 0.45), rng.uniform(-45.0, 45.0)
        world.state.objects["cube_l1"] = Pose.from_xyz_yaw(x, y, 0.766, math.radians(yaw))
        op = Op(0, OpKind.GRAB, "left", NO_SPAN, object="cube_l1")
        goal = arm_goal(op, spec, scene, world.state, world.q, world.q, coupled.kin, regions)
        chk = coupled.checkers.get(world.state, wall=False, moving=[spec.arm("left").group], allowed=goal.allowed)
        sols, _ = solve_goal(coupled.ik, world, goal, chk)
        if sols:
            apply_op(spec, scene, coupled.kin, world, op, sols[0])
            # the start configuration (table 5.5) has the right hand at cube_r1, as if it had just
            # put it down there: its first motion may leave it in contact
            world.released["right"] = "cube_r1"
            return world


def carry_runs(ctx, case, args, bar, make_req) -> dict:
    spec = ctx.spec
    scene = ctx.scene(case.scene)
    planner = ctx.planners[case.scene]
    coupled = CoupledPlanner(spec, scene, CheckerCache(spec, scene))
    rng = np.random.default_rng(args.seed)
    ok, plan_s, durations, lengths, statuses, chains = 0, [], [], [], {}, []
    for k in range(args.runs):
        world = World(spec, scene, spec.configuration(scene.start))
        x, y, yaw = rng.uniform(0.62, 0.85), rng.uniform(-0.15, 0.15), rng.uniform(60.0, 120.0)
        target = Pose.from_xyz_yaw(x, y, 0.766, math.radians(yaw))
        t0 = time.perf_counter()
        try:
            grab = coupled.grab_both(world, "tray_1", then=target)
            approach = planner.plan(
                _joint_request(make_req, ctx, case, world, grab.goal, (("tray_1", "left"), ("tray_1", "right")), args.seed + k)
            )
            if not approach.solved:
                statuses[str(approach.status)] = statuses.get(str(approach.status), 0) + 1
                bar.advance(note=case.name)
                continue
            meet(spec, world, grab)
            grasp_both(spec, scene, coupled.kin, world, grab)
            carry = coupled.place_both(world, "tray_1", target)
        except CoupledError:
            statuses["no carry"] = statuses.get("no carry", 0) + 1
            bar.advance(note=case.name)
            continue
        plan_s.append(time.perf_counter() - t0)
        assert carry.carry is not None
        chain = _executed_chain(spec, scene, approach.trajectory, grab, carry, coupled)
        if chain is None:  # the simulator refused a motion: a failure, not a figure
            statuses["execution failed"] = statuses.get("execution failed", 0) + 1
            plan_s.pop()
            bar.advance(note=case.name)
            continue
        ok += 1
        statuses["solved"] = statuses.get("solved", 0) + 1
        chains.append(chain)
        durations.append(approach.trajectory.duration + carry.carry.duration)
        lengths.append(approach.path_length_rad + float(np.sum(np.linalg.norm(np.diff(carry.carry.positions, axis=0), axis=1))))
        bar.advance(note=case.name)
    out = _stats(args.runs, ok, plan_s, durations, lengths, statuses, case.deadline_s)
    out["max_chain_error_mm"] = max((c[0] for c in chains), default=float("nan"))
    out["max_chain_error_deg"] = max((c[1] for c in chains), default=float("nan"))
    return out


def _executed_chain(spec, scene, approach, grab, carry, coupled) -> tuple[float, float] | None:
    """Run the approach and the carry in the kinematic simulator (as a task would): the closed
    chain's largest error over the carry's samples [mm, deg], or None where a motion is refused."""
    world = World(spec, scene, spec.configuration(scene.start))
    touching = tuple(("tray_1", s) for s in spec.arms)
    if not execute(world, approach, math.radians(1.0), touching + world.contact_allowances()).ok:
        return None
    grasp_both(spec, scene, coupled.kin, world, grab)
    ex = execute(world, carry.carry, math.radians(1.0), touching + world.contact_allowances())
    if not ex.ok or ex.chain_error is None:
        return None
    return ex.chain_error[0] * 1000.0, math.degrees(ex.chain_error[1])

"""``bimanual plan-task GOAL.yaml -o OUT.task``: the script writes itself.

A goal says what should end where -- objects to targets (`place`), slots to fill with
objects the planner chooses (`fill`) -- and plan-task decides which hand takes which
object, which two jobs share a synchronous step, and in what order: a cost model from our
own parts (IK reach with the grasp set, the timing's rest-to-rest bound, the classifier's
shared band and the combined goal check) and OR-Tools CP-SAT (deterministic: one worker, a
fixed seed, a deterministic time limit). The script it writes is validated; a step
validation refuses becomes a constraint and the model is solved again. Where the model's
sum for the nearest-pairs-first baseline is within 15 % of the best plan's (closer than the
model can tell), the baseline is validated too; the plan whose validated prediction moves
least is written. With --compare the baseline is validated always.

goal file:
  scene: scenes/dlr_logo.yaml          # relative to the goal file
  start: cubes_5_2                     # optional
  place:                               # objects to given targets
    carafe: {at: [0.70, 0.30, 0.766, 0]}   # x, y, z [m], yaw [deg]
    glass_1: tray_spot                     # a slot
  fill:                                # slots filled by objects the planner chooses
    - {slots: "D*", objects: "cube_*"}     # globs, as in the language
    - {slots: [L1, L2, R1], type: cube}

A target where an object stands at the start: an object that may fill it stays there; another
of the goal's objects is moved away before anything arrives there (the order keeps that); an
object the goal does not move is an error. (In place: within 2 cm of the target.) An object
carried with both hands (a tray) is not planned: write its steps in the script yourself.
A target given as {at: ...} must rest on a support (its z the support's top, the object's
footprint inside it) and keep clear of the goal's other targets: checked at the goal's line.
"""

from __future__ import annotations

import argparse
import sys

from executor.taskplan.relay import RELAY_CHOICES


def add_parser(sub) -> None:
    p = sub.add_parser("plan-task", help="write a task script from a goal: which hand takes what, in what pairs and order",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("goal", help="the goal file (YAML)")
    p.add_argument("-o", "--out", required=True, metavar="OUT.task", help="the task script to write")
    p.add_argument("--seed", type=int, default=1, help="the solver's seed [default: 1]")
    p.add_argument(
        "--explain", action="store_true", help="print the assignment, every step's predicted duration, the lower bound and the gap"
    )
    p.add_argument("--baseline", action="store_true", help="write the nearest-pairs-first baseline instead (to compare)")
    p.add_argument("--compare", action="store_true", help="validate the baseline always (by default only where the model puts it within 15 %% of the CP-SAT plan), write the one predicted to move less")
    p.add_argument(
        "--relay",
        choices=RELAY_CHOICES,
        default="auto",
        help="how an object that must change sides (it stands on one arm's side, its target on the other's) gets there: "
        "auto (the model chooses the quickest: one arm carrying it across, a hand-over, or a put-down in the middle for the "
        "other hand), or only that way [default: auto]",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from executor.errors import check_output_paths
    from executor.taskplan.script import plan_task
    from robots.textio import write_atomic

    check_output_paths(out=args.out)
    r = plan_task(args.goal, args.out, seed=args.seed, baseline=args.baseline, compare=args.compare, relay=args.relay)
    write_atomic(args.out, r.text)
    if args.explain:
        explain(r)
    strategies = ", ".join(f"{k} {v}" for k, v in sorted(r.strategies().items()))
    chosen = (f"the {r.chosen} plan, the least of the validated " + ", ".join(f"{k} {v:.1f} s" for k, v in r.alternatives.items())
              if len(r.alternatives) > 1 else f"the {r.chosen} plan")  # fmt: skip
    print(f"{args.out}: {len(r.predictions)} steps ({strategies}), predicted motion {r.predicted_s:.1f} s; {chosen}; lower bound "
          f"{r.plan.lower_bound_s:.1f} s; planned in {r.timings['total_s']:.2f} s; validated"
          + (f" after {r.rounds} rounds ({len(r.refused)} refusals became constraints)" if r.rounds > 1 else ""))  # fmt: skip
    return 0


def explain(r) -> None:
    out = sys.stdout
    plan, model = r.plan, r.model
    print(f"goal {r.goal.path}: {len(r.goal.objects)} objects may move; {len(model.jobs)} feasible jobs (object, arm, target)", file=out)
    print(f"{'pair':>4s}  {'left':24s} {'right':24s} {'grab model':>16s} {'place model':>17s}", file=out)
    for k, st in enumerate(plan.steps, start=1):
        if st.relay is not None:
            rl = st.relay
            print(f"{k:4d}  {rl.obj} -> {rl.target.label}: {rl.how} from the {rl.giver} hand to the {rl.receiver} "
                  f"{st.grab_s:5.1f} s grab, {st.place_s:5.1f} s the rest", file=out)  # fmt: skip
            continue
        side = lambda j: f"{j.obj} -> {j.target.label}" if j else "-"  # noqa: E731
        waits = ", ".join(f"after {j.target.occupant} left {j.target.label}" for j in st.jobs if j.target.occupant)
        print(f"{k:4d}  {side(st.left):24s} {side(st.right):24s} {st.grab_s:5.1f} s {st.grab_strategy:9s} {st.place_s:5.1f} s {st.place_strategy:10s}"
              + (f" ({waits})" if waits else ""), file=out)  # fmt: skip
    print("validated, step by step (strategy as validate predicts it, motion from its goal configurations):", file=out)
    for p, t in zip(r.predictions, r.per_step_s, strict=True):
        print(
            f"  step {p.step.index:3d} line {p.step.span.line:3d}: {p.step.describe():44s} {p.decision.strategy!s:10s} {t:5.2f} s", file=out
        )
    lb = plan.lower_bound_s
    sums = {s: sum(j.duration_s for st in plan.steps for j in st.jobs if j.arm == s) for s in ("left", "right")}
    for rl in (st.relay for st in plan.steps if st.relay is not None):
        sums[rl.giver] += rl.giver_s
        sums[rl.receiver] += rl.receiver_s
    print(f"lower bound (CP-SAT's bound on max(sum left, sum right) over every assignment): {lb:.1f} s; sum left "
          f"{sums['left']:.1f} s, sum right {sums['right']:.1f} s", file=out)  # fmt: skip
    print(f"predicted motion {r.predicted_s:.1f} s: {r.predicted_s / lb - 1:+.0%} over the bound; the model's own sum "
          f"{plan.makespan_s:.1f} s ({plan.status})", file=out)  # fmt: skip
    for line in r.refused:
        print(f"  refused in an earlier round, then constrained: {line[:150]}", file=out)

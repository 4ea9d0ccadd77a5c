"""The plan written as a task script, validated, and solved again with what validation refused.

Every pair of jobs is two `move_both` steps (grab, place), a job without a partner two
one-arm lines; each step carries a comment: why the pair goes together, the strategy the
model expects and its predicted duration. The script then goes through `validate`'s own
prediction; a step it refuses becomes a constraint -- a pair that cannot share a step is
not paired again, a job whose grasp or place fails is not chosen again -- and the model is
solved anew (at most MAX_ROUNDS times).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from executor.taskplan.goal import Goal, GoalError, Unreachable, _natural, load_goal
from executor.taskplan.model import Model, build, mover, restricted
from executor.taskplan.relay import KINDS
from executor.taskplan.solve import Plan, Step, Unplannable, greedy, moves, solve

MAX_ROUNDS = 8


@dataclass
class Result:
    goal: Goal
    model: Model
    plan: Plan
    text: str
    predictions: list  # validate's StepPrediction per step of the script
    rounds: int
    timings: dict[str, float] = field(default_factory=dict)
    refused: list[str] = field(default_factory=list)  # what validation refused in earlier rounds
    per_step_s: list[float] = field(default_factory=list)  # validated prediction of each step's motion
    predicted_s: float = 0.0
    alternatives: dict[str, float] = field(default_factory=dict)  # candidate -> its validated prediction
    chosen: str = ""

    def strategies(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for p in self.predictions:
            out[str(p.decision.strategy)] = out.get(str(p.decision.strategy), 0) + 1
        return out


def write(goal: Goal, plan: Plan, out: Path, *, source: str) -> str:
    """The task script of ``plan``; the scene's path relative to ``out``'s folder (absolute where
    the two share no folder but the root: ../../../work/... says nothing a reader can use)."""
    here, there = out.resolve().parent, Path(goal.scene.file).resolve()
    scene = str(there) if os.path.commonpath([here, there]) == here.anchor else os.path.relpath(there, here)
    lines = [
        f"# Written by `bimanual plan-task {source}`: {len(plan.steps)} step{'' if len(plan.steps) == 1 else 's'} (each a pair of jobs, one job or a relay); predicted motion {PREDICTED_MARK}",
        f"# (the model's {plan.makespan_s:.1f} s; its lower bound {plan.lower_bound_s:.1f} s: no assignment of its jobs is shorter; {plan.status}).",
        f'scene "{scene}"',
    ]
    if goal.start:
        lines.append(f"start {goal.start}")
    if goal.already:
        lines.append("# already in place at the start: " + ", ".join(f"{o} at {t}" for t, o in sorted(goal.already.items(), key=lambda kv: _natural(kv[0]))))
    for k, st in enumerate(plan.steps, start=1):
        lines.append("")
        lines.append(f"# {k}: {_why(st)}")
        if waits := [f"{t.occupant} has left {t.label}" for obj, t in moves(st) if t.occupant not in (None, obj)]:
            lines.append(f"#    (after {' and '.join(waits)}: {'it' if len(waits) == 1 else 'each'} stood there at the start)")
        if st.relay is not None:
            lines += _relay_lines(st)
        elif st.left and st.right:
            lines += [
                f"# grab: {st.grab_strategy}, {st.grab_s:.1f} s predicted",
                "move_both:",
                f"    left: grab {st.left.obj}",
                f"    right: grab {st.right.obj}",
            ]
            lines += [f"# place: {st.place_strategy}, {st.place_s:.1f} s predicted", "move_both:",
                      f"    left: place {st.left.obj} at {st.left.target.label}", f"    right: place {st.right.obj} at {st.right.target.label}"]  # fmt: skip
        else:
            (j,) = st.jobs
            lines += [f"grab {j.arm} {j.obj}", f"place {j.arm} {j.obj} at {j.target.label}"]
    lines += ["", f"# both arms back to the start: {plan.home_s:.1f} s predicted", "home", ""]
    return "\n".join(lines)


def _relay_lines(st: Step) -> list[str]:
    rl = st.relay
    g, r, o = rl.giver, rl.receiver, rl.obj
    if rl.how == "handover":
        return [f"grab {g} {o}", f"handover {o} from {g} to {r}", f"place {r} {o} at {rl.target.label}"]
    x, y, z = rl.spot.position
    return [f"grab {g} {o}", f"place {g} {o} at ({x:.3f} m, {y:.3f} m, {z:.3f} m)", "move_both:", f"    {g}: home",
            f"    {r}: grab {o}", f"place {r} {o} at {rl.target.label}"]  # fmt: skip


def _why(st: Step) -> str:
    if st.relay is not None:
        rl = st.relay
        way = "hands it over" if rl.how == "handover" else "puts it down in the middle for the other hand"
        if rl.forced:
            against = f"--relay {rl.how}: no other way weighed"
        else:
            against = "against " + (", ".join(f"{k} {v:.1f} s" for k, v in sorted(rl.others.items())) or "no other way")
            against += "" if any("crossing" in k for k in rl.others) else "; no arm reaches both alone"
        return f"{rl.obj} -> {rl.target.label}: it must change sides -- the {rl.giver} arm {way} ({rl.how} {rl.duration_s:.1f} s in the model{'; ' if rl.forced else ' '}{against})"
    if not (st.left and st.right):
        (j,) = st.jobs
        return f"{j.obj} -> {j.target.label} ({j.arm}) alone: no partner job is left for the other arm"
    both = f"{st.left.obj} -> {st.left.target.label} (left) with {st.right.obj} -> {st.right.target.label} (right)"
    if st.grab_strategy == st.place_strategy == "parallel":
        return f"{both}: all four poses outside the shared band, so both steps can run in parallel"
    if "sequential" in (st.grab_strategy, st.place_strategy):
        return f"{both}: paired although a step must run in turn -- no partner makes the pair shorter"
    return f"{both}: a target lies in the shared band, but the two goal configurations are free together (joint)"


def plan_task(goal_path: str | Path, out: str | Path, *, seed: int = 1, baseline: bool = False, compare: bool = False,
              text: str | None = None, root: Path | None = None, relay: str = "auto") -> Result:  # fmt: skip
    """Plan ``goal_path`` into a script for ``out``; GoalError if the goal cannot be reached.

    The CP-SAT plan (``baseline``: the nearest-pairs-first baseline instead), and the baseline
    as well where the model says it moves less (``_baseline_may_win``); ``compare``: both go
    through validation always; the one whose validated prediction moves less is written
    (``Result.alternatives`` has the predictions). ``text``, ``root``: a server's submission
    (the goal's text as if it were the file at ``goal_path``; its scene inside ``root``).
    ``relay``: how an object that must change sides gets there (executor/taskplan/relay.py):
    auto (the model chooses), crossing, handover or put-down."""
    t0 = time.perf_counter()
    goal = load_goal(goal_path, text, root)
    model = build(goal, relay)
    timings = {"model_s": time.perf_counter() - t0}
    if model.unreachable:
        obj, why = next(iter(model.unreachable.items()))
        if obj in goal.place or sum(len(s) for s, _ in goal.fill) > len(goal.objects) - len(model.unreachable):
            raise Unreachable(f"{goal.path}: {obj}: {why}")
    out = Path(out)
    makers = {"CP-SAT": (model, lambda bj, bp: solve(model, seed, bj, bp)), "baseline": (model, lambda bj, bp: greedy(model, bj, bp))}
    if not compare:
        makers = {k: v for k, v in makers.items() if (k == "baseline") == baseline}
    if relay == "auto" and model.relays and not baseline:
        # objects that change sides: every way validated too, the one predicted to move least
        # written (the solver's estimate is sequence-free: a hand-over's meeting depends on
        # where the arms stand, which validation knows)
        for way in ("crossing", *KINDS):
            m = restricted(model, way)
            makers[f"{way} only"] = (m, lambda bj, bp, m=m: solve(m, seed, bj, bp))
    results, problems = {}, {}
    for name, (m, make) in makers.items():
        try:
            results[name] = _validated(goal, m, make, out, str(goal_path), timings)
        except GoalError as exc:
            problems[name] = exc
    if results and "baseline" not in makers and _baseline_may_win(model, results):
        try:
            results["baseline"] = _validated(goal, model, lambda bj, bp: greedy(model, bj, bp), out, str(goal_path), timings)
        except GoalError as exc:
            problems["baseline"] = exc
    if not results:
        raise next(iter(problems.values()))
    best = min(results.values(), key=lambda r: r.predicted_s)
    best.alternatives = {name: r.predicted_s for name, r in results.items()}
    best.chosen = next(name for name, r in results.items() if r is best)
    best.text = best.text.replace(PREDICTED_MARK, f"{best.predicted_s:.1f} s ({best.chosen}; " + ", ".join(
        f"{n} {v:.1f} s" for n, v in best.alternatives.items()) + ")", 1)  # fmt: skip
    timings["total_s"] = time.perf_counter() - t0
    best.timings = timings
    return best


PREDICTED_MARK = "<validated prediction>"
BASELINE_TIE = 1.15  # the baseline validated too where the model's sum for it is within this of the best plan's


def _baseline_may_win(model: Model, results: dict[str, Result]) -> bool:
    """Whether the nearest-pairs-first baseline is a candidate too: where the model's sum for it
    is within BASELINE_TIE of the least of the plans validated -- closer than the model's own
    error (predictions within 15 % of the executed motion, issue 23), so the model cannot tell
    them apart and validation's prediction decides. (What validation refused is banned for the
    rest of a search, also where it failed only in that plan's order or company; a baseline may
    do without it: a dual-Panda goal's CP-SAT plan ran 11.6 s, its baseline 8.2 s, the model's
    sums 14.4 s and 11.2 s.) A further validation costs time, so only then: the DLR logo's
    baseline sums 1.19x its plan's and is not validated."""
    try:
        rival = greedy(model)
    except Unplannable:
        return False
    return rival is not None and rival.makespan_s < BASELINE_TIE * min(r.plan.makespan_s for r in results.values())


def _validated(goal: Goal, model: Model, make, out: Path, source: str, timings: dict) -> Result:
    """A plan from ``make(banned_jobs, banned_pairs)``, written and validated; what validation
    refuses is banned and the plan made again."""
    from dsl.errors import DSLError
    from executor.load import load_task
    from executor.predict import predict

    banned_jobs: set = set()
    banned_pairs: set = set()
    refused: list[str] = []
    for rounds in range(1, MAX_ROUNDS + 1):
        t1 = time.perf_counter()
        try:
            plan = make(banned_jobs, banned_pairs)
        except Unplannable as exc:
            why = f" (validation had refused {_refusals(refused)})" if refused else ""
            raise Unreachable(f"{goal.path}: no plan: {exc}{why}") from None
        timings["solve_s"] = timings.get("solve_s", 0.0) + time.perf_counter() - t1
        if plan is None and refused:  # what validation refused took the last ways away: say so, not "no arm"
            raise Unreachable(f"{goal.path}: validation refused every assignment left ({_refusals(refused)}); without the refused steps, {_unfilled(model, banned_jobs)}")
        if plan is None:
            raise Unreachable(f"{goal.path}: no assignment reaches every target: " + _unfilled(model, banned_jobs))
        text = write(goal, plan, out, source=source)
        t2 = time.perf_counter()
        try:
            task = load_task(out, text=text)
        except DSLError as exc:  # a bug of ours: say it plainly
            raise GoalError(f"{goal.path}: the written script does not parse: {exc.diagnostics[0].render()}") from None
        predictions, diags = predict(task.graph, task.spec, task.scene)
        timings["validate_s"] = timings.get("validate_s", 0.0) + time.perf_counter() - t2
        errors = [d for d in diags if d.severity == "error"]
        if not errors:
            per_step = predicted_motion(task, predictions)
            return Result(goal, model, plan, text, predictions, rounds, refused=refused, per_step_s=per_step, predicted_s=sum(per_step))
        before = set(banned_pairs)  # a pair refused twice in one round is banned once; its jobs only in a later round
        for k in sorted({_pair_at(text, d.span.line) for d in errors} - {None}):
            _ban(plan.steps[k], before, banned_jobs, banned_pairs)
        refused += [f"line {d.span.line}: {d.message}" for d in errors]
    raise GoalError(f"{goal.path}: validation still refuses the script after {MAX_ROUNDS} rounds: {refused[-1]}")


def _refusals(refused: list[str]) -> str:
    """What validation refused in the rounds before, for a message that ends the search."""
    more = f"; and {len(refused) - 1} more" if len(refused) > 1 else ""
    return f"an earlier draft's {refused[0]}{more}"


def _ban(st: Step, before: set, banned_jobs: set, banned_pairs: set) -> None:
    """The constraint for a refused pair: it is not formed again; a one-arm job, a relay, or a
    pair refused already in an earlier round, is not chosen again."""
    if st.relay is not None:
        banned_jobs.add(st.relay.key)
    elif st.left and st.right and (st.left.target.label, st.right.target.label) not in before:
        banned_pairs.add((st.left.target.label, st.right.target.label))
    else:
        banned_jobs.update(j.key for j in st.jobs)


def step_kind(pred) -> str:
    """A validated step's kind for the motion model: its strategy and what it does, e.g. "joint place"."""
    from dsl.graph import OpKind

    kinds = {op.kind for op in pred.step.ops}
    what = "grab" if OpKind.GRAB in kinds else "place" if OpKind.PLACE in kinds else "move" if kinds & {OpKind.MOVE, OpKind.HOME} else "two hands"
    return f"{pred.decision.strategy} {what}"


def predicted_motion(task, predictions) -> list[float]:
    """Per step of a validated script, its predicted motion: the timing's rest-to-rest bound
    from where each arm stands to the goal validation chose for it (times the robot's motion_over_bound),
    the longer arm's for a parallel or joint step, both in turn for a sequential one."""
    spec = task.spec
    move_s = mover(spec)
    idx = {s: spec.indices(spec.arm(s).group) for s in spec.arms}
    q0 = spec.configuration(task.graph.start or task.scene.start)
    at = {s: q0[idx[s]].copy() for s in spec.arms}
    out = []
    for p in predictions:
        times = {}
        for side, goal in (p.goals or {}).items():
            if goal is None or side not in at or len(goal) != len(at[side]):
                continue
            times[side] = move_s(side, at[side], np.asarray(goal))
            at[side] = np.asarray(goal, dtype=float).copy()
        out.append(sum(times.values()) if str(p.decision.strategy) == "sequential" else max(times.values(), default=0.0))
    return out


def _pair_at(text: str, line: int) -> int | None:
    """Which pair (0-based) a script line belongs to: pairs start at their `# k:` comment."""
    k = None
    for n, raw in enumerate(text.splitlines(), start=1):
        if raw.startswith("# ") and raw[2:].split(":", 1)[0].isdigit():
            k = int(raw[2:].split(":", 1)[0]) - 1
        if n >= line:
            return k
    return k


def _unfilled(model: Model, banned: set) -> str:
    goal = model.goal
    reach = {j.target.label for j in model.jobs if j.key not in banned}
    for slots, objs in goal.fill:
        for s in slots:
            if s.label not in reach:
                return f"no arm can put any of {', '.join(objs[:3])}{'…' if len(objs) > 3 else ''} at {s.label}"
    for o, t in goal.place.items():
        if not any(j.obj == o and j.target.label == t.label for j in model.jobs if j.key not in banned):
            return f"no arm can put {o} at {t.label}"
    for t in goal.all_targets():
        if t.occupant is not None and not any(j.obj == t.occupant for j in [*model.jobs, *model.relays] if j.key not in banned):
            return f"{t.occupant} stands on {t.label} at the start and must leave it first, but no arm can take it to any of its targets"
    return "the reachable jobs cannot cover every slot with different objects"

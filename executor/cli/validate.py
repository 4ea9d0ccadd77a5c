"""``bimanual validate TASK``: check a task script offline, before anything is planned.

Syntax, meaning (objects, slots, hands, units, ...) and kinematics: every grasp and
every place target must have a collision-free IK solution in the world as it will be
at that moment; placed objects must rest on a support. Every two-arm step gets the
strategy the executor will choose (thesis fig. 5.9) and why.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter

from executor.classify import Strategy
from executor.report_text import clip, where
from executor.validation import validate


def add_parser(sub) -> None:
    p = sub.add_parser(
        "validate",
        help="check a task script offline and predict each step's strategy",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("task", help="task script, e.g. tasks/dlr_logo.task")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument(
        "--strategy",
        choices=["auto", "parallel", "joint", "sequential"],
        default="auto",
        help="force every two-arm step's strategy [default: auto]",
    )
    p.add_argument("--verbose", action="store_true", help="also print what each hand holds after every step, and the time taken")
    p.set_defaults(handler=run)


OP_COLUMN_MAX = 72


def run(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    v = validate(args.task, strategy=args.strategy)
    elapsed = time.perf_counter() - t0
    if args.json:
        print(json.dumps(v.to_json(), indent=2))
        return 0 if v.valid else 1
    if v.task is None:  # the script (or its scene) could not be read, parsed or checked
        if v.problems and not v.errors:
            for p in v.problems:
                print(f"error: {p}", file=sys.stderr)
            return 1
        for d in v.warnings + v.errors:
            print(d.render(), file=sys.stderr)
        n = len(v.errors)
        print(f"{args.task}: invalid ({n} error{'s' if n != 1 else ''})", file=sys.stderr)
        return 1
    task, predictions = v.task, v.predictions
    for d in v.warnings:
        print(d.render(), file=sys.stderr)
    for d in v.errors:
        print(d.render(), file=sys.stderr)
    valid = v.valid
    counts = Counter(p.decision.strategy for p in predictions)
    two = [p for p in predictions if p.step.two_arm]
    print(
        f"{args.task}: {'valid' if valid else 'INVALID'}; {len(predictions)} steps, {len(task.graph.ops)} operations; scene {task.scene.name}"
    )
    print(
        "  two-arm steps: "
        + ", ".join(f"{s.value} {counts.get(s, 0)}" for s in (Strategy.PARALLEL, Strategy.JOINT, Strategy.SEQUENTIAL))
        + f" (of {len(two)})"
    )
    width = min(OP_COLUMN_MAX, max([len(p.step.describe()) for p in predictions] + [9]))
    lines = [where(p.step.span.file, p.step.span.line, str(task.path)) for p in predictions]
    wl = max([len(w) for w in lines] + [4])
    # --verbose: what each hand holds once the step is done (a hand-over moves it across)
    hands = [_hands(p.holds) for p in predictions] if args.verbose else ["" for _ in predictions]
    hw = max(len(h) for h in hands) + 1 if args.verbose else 0
    head = f"{'hands after':{hw}s}" if args.verbose else ""
    print(f"  {'step':>4s} {'line':>{wl}s}  {'operation':{width}s} {head}{'strategy':10s} reason")
    for p, w, h in zip(predictions, lines, hands, strict=True):
        print(
            f"  {p.step.index:4d} {w:>{wl}s}  {clip(p.step.describe(), width):{width}s} {h:{hw}s}{p.decision.strategy.value:10s} {p.decision.reason}"
        )
    if args.verbose:
        print(f"validated in {elapsed:.2f} s")
    return 0 if valid else 1


def _hands(holds: dict[str, str]) -> str:
    """``L cube_1 R -``; an object both hands hold once: ``L+R tray_1``."""
    left, right = holds.get("left"), holds.get("right")
    if left is not None and left == right:
        return f"L+R {left}"
    return f"L {left or '-'} R {right or '-'}"

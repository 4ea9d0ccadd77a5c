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
from pathlib import Path

from dsl.errors import Diagnostic, DSLError
from executor.classify import Strategy
from executor.load import load_task, with_source
from executor.predict import predict
from executor.report import clip
from robots.errors import InputFileError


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
    p.add_argument("--verbose", action="store_true", help="also print the time taken")
    p.set_defaults(handler=run)


OP_COLUMN_MAX = 72


def _where(span, task: str) -> str:
    """The step's line, with its file when it comes from an included script."""
    return str(span.line) if Path(span.file).resolve() == Path(task).resolve() else f"{Path(span.file).name}:{span.line}"


def _result(valid: bool, errors: list[Diagnostic], steps: list[dict], warnings: list[Diagnostic]) -> dict:
    return {
        "valid": valid,
        "errors": [{"line": d.span.line, "col": d.span.column, "message": d.message, "file": d.span.file, "hint": d.hint} for d in errors],
        "warnings": [{"line": d.span.line, "col": d.span.column, "message": d.message, "file": d.span.file} for d in warnings],
        "steps": steps,
    }


def run(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    try:
        task = load_task(args.task)
    except DSLError as exc:
        diags = [with_source(d) for d in exc.diagnostics]
        errors = [d for d in diags if d.severity == "error"]
        if args.json:
            print(json.dumps(_result(False, errors, [], [d for d in diags if d.severity != "error"]), indent=2))
        else:
            for d in diags:
                print(d.render(), file=sys.stderr)
            print(f"{args.task}: invalid ({len(errors)} error{'s' if len(errors) != 1 else ''})", file=sys.stderr)
        return 1
    except InputFileError as exc:
        if args.json:
            print(
                json.dumps(
                    {"valid": False, "errors": [{"line": 0, "col": 0, "message": str(p)} for p in exc.problems], "steps": []}, indent=2
                )
            )
            return 1
        raise
    forced = None if args.strategy == "auto" else Strategy(args.strategy)
    predictions, kin_errors = predict(task.graph, task.spec, task.scene, forced=forced)
    kin_errors = [with_source(d) for d in kin_errors]
    steps = [
        {
            "index": p.step.index,
            "file": p.step.span.file,
            "line": p.step.span.line,
            "op": p.step.describe(),
            "strategy": str(p.decision.strategy),
            "reason": p.decision.reason,
        }
        for p in predictions
    ]
    elapsed = time.perf_counter() - t0
    valid = not kin_errors
    if args.json:
        print(json.dumps(_result(valid, kin_errors, steps, task.warnings), indent=2))
        return 0 if valid else 1
    for d in task.warnings:
        print(with_source(d).render(), file=sys.stderr)
    for d in kin_errors:
        print(d.render(), file=sys.stderr)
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
    where = [_where(p.step.span, str(task.path)) for p in predictions]
    wl = max([len(w) for w in where] + [4])
    print(f"  {'step':>4s} {'line':>{wl}s}  {'operation':{width}s} {'strategy':10s} reason")
    for p, w in zip(predictions, where, strict=True):
        print(
            f"  {p.step.index:4d} {w:>{wl}s}  {clip(p.step.describe(), width):{width}s} {p.decision.strategy.value:10s} {p.decision.reason}"
        )
    if args.verbose:
        print(f"validated in {elapsed:.2f} s")
    return 0 if valid else 1

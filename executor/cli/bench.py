"""``bimanual bench NAME``: benchmarks that print figures, ratios and the thesis' figures.

Timings are medians over many repetitions on a shared machine: compare ratios
within one run, not absolute numbers across runs.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
from pathlib import Path

BENCHES = {
    "ik": "executor.bench.ik",
    "collision": "executor.bench.collision",
    "planning": "executor.bench.planning",
    "tasks": "executor.bench.tasks",
    "validate": "executor.bench.validate",
    "replay": "executor.bench.replay",
    "serve": "executor.bench.serve",
    "motion": "executor.bench.motion",
    "compliance": "executor.bench.compliance",
    "physics": "executor.bench.physics",
    "campaign": "executor.bench.campaign",
    "thesis": "executor.bench.thesis",
    "plan-task": "executor.bench.plan_task",
    "relays": "executor.bench.relays",
}


def add_parser(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="run a benchmark (ik, collision, planning, tasks, motion, validate, replay, serve, compliance, physics, campaign, thesis, plan-task, relays)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bsub = p.add_subparsers(dest="bench", metavar="NAME", parser_class=sub._parser_class)
    bsub.required = True
    for name, mod in BENCHES.items():
        try:
            m = importlib.import_module(mod)
        except ImportError:
            continue
        bp = bsub.add_parser(name, help=m.HELP, description=m.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
        bp.add_argument("--json", metavar="FILE", help="also write the figures as one flat JSON object")
        bp.add_argument("--seed", type=int, default=0, help="random seed [default: 0]")
        m.add_arguments(bp)
        bp.set_defaults(handler=lambda args, m=m: _run(m, args))


def _run(module, args: argparse.Namespace) -> int:
    figures, thesis = module.run(args)
    if args.json:
        write_json(Path(args.json), figures, thesis)
        print(f"figures written to {args.json}")
    return 0


def write_json(path: Path, figures: dict[str, float], thesis: dict[str, float]) -> None:
    """One flat object of numbers (keys carry units) plus a "thesis" object."""
    clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in figures.items()}
    path.write_text(json.dumps({**clean, "thesis": thesis}, indent=2, sort_keys=True) + "\n")

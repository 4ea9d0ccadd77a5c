"""Validation at scale and command start-up (issue 10.14, 10.15).

Start-up: ``bimanual --help`` and ``bimanual validate tasks/dlr_logo.task`` as a user
runs them (a fresh interpreter each time), median of ``--repeat`` runs.

Scale: generated scripts of 100, 1,000 and 10,000 operations on the 22-cube scene
(hands opening and closing, an arm moving to a pose and home, two-arm steps), validated
in this process (parse, check, lower, offline kinematics); the cost per operation
should stay flat as the script grows.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from executor.argtypes import int_list, positive_int
from executor.load import load_task
from executor.predict import predict

HELP = "validation cost per operation (100 to 10,000 operations) and command start-up times"
ROOT = Path(__file__).resolve().parents[2]
BLOCK = (
    "open left",
    "close left",
    "move right to (0.7, -0.4, 1.0)",
    "home right",
    "move_both:",
    "    left: move to (0.7, 0.4, 1.0)",
    "    right: open",
    "home",
)
OPS_PER_BLOCK = 8  # the move_both counts two


def add_arguments(p) -> None:
    p.add_argument("--sizes", type=int_list, default=[100, 1000, 10000], help="operations per generated script [default: 100,1000,10000]")
    p.add_argument("--repeat", type=positive_int, default=5, help="start-up runs per command (median) [default: 5]")


def script(n_ops: int) -> str:
    """A valid script of about n_ops operations (a multiple of 8)."""
    scene = (ROOT / "tasks" / "scenes" / "cubes_22.yaml").as_posix()
    lines = [f'scene "{scene}"', ""]  # from the scene's start
    for _ in range(max(1, n_ops // OPS_PER_BLOCK)):
        lines.extend(BLOCK)
    return "\n".join(lines) + "\n"


def _startup(cmd: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run(args):
    figures: dict[str, float] = {}
    sizes = list(args.sizes)
    exe = [sys.executable, "-m", "executor.cli"]
    help_s = _startup([*exe, "--help"], args.repeat)
    validate_s = _startup([*exe, "validate", "tasks/dlr_logo.task"], args.repeat)
    figures.update(startup_help_s=help_s, startup_validate_dlr_logo_s=validate_s)
    print(f"start-up, median of {args.repeat} runs (fresh interpreter each):")
    print(f"  bimanual --help                        {help_s:6.3f} s   (target < 0.3 s)")
    print(f"  bimanual validate tasks/dlr_logo.task  {validate_s:6.3f} s   (target < 0.5 s)")
    print("validation at scale (in process: parse, check, lower, offline kinematics):")
    print(f"  {'operations':>10s} {'lines':>7s} {'total [s]':>10s} {'per op [ms]':>12s}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            path = Path(tmp) / f"ops_{n}.task"
            path.write_text(script(n))
            t0 = time.perf_counter()
            task = load_task(path)
            predictions, errors = predict(task.graph, task.spec, task.scene)
            total = time.perf_counter() - t0
            if errors:
                raise RuntimeError(f"generated script invalid: {errors[0].message}")
            ops = sum(len(p.step.ops) for p in predictions)
            figures[f"validate_{n}_ops_s"] = total
            figures[f"validate_{n}_ms_per_op"] = 1e3 * total / ops
            lines = path.read_text().count("\n")
            print(f"  {ops:10d} {lines:7d} {total:10.3f} {1e3 * total / ops:12.3f}")
    if len(sizes) >= 2:
        a, b = sizes[0], sizes[-1]
        flat = figures[f"validate_{b}_ms_per_op"] / figures[f"validate_{a}_ms_per_op"]
        figures["per_op_ratio_largest_to_smallest"] = flat
        print(f"  cost per operation, {b:,} vs {a:,} operations: {flat:.2f}x (flat = 1.0 or less)")
    return figures, {}

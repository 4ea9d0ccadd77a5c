"""Motion-time benchmark: how far each task's motion is from a simple lower bound (issue 11).

Every task script in tasks/ runs once (auto strategies, ``--seed``). For each step, the lower
bound is the slowest joint's time-optimal rest-to-rest time from its value at the step's start
to its value at the step's end under the profile's velocity and acceleration limits (no jerk
limit, no obstacles, no coordination); the ratio of the motion time to the sum of these bounds
says how much time the timing leaves on the table. Today's timing is ``segments``: every
straight piece of a path from rest to rest (the arm stops at every corner).
"""

from __future__ import annotations

import math

import numpy as np

from executor.argtypes import PROJECT
from executor.load import load_task
from executor.progress import Progress
from executor.runner import Runner, RunSettings

HELP = "motion time of every task against a rest-to-rest lower bound, per task and per strategy"


def add_arguments(p) -> None:
    p.add_argument("--tasks", default="", help="comma-separated task names under tasks/ [default: all]")


class _Recorder:
    """The whole joint vector at every step's start and end."""

    def __init__(self) -> None:
        self.runner: Runner | None = None
        self.starts: dict[int, np.ndarray] = {}
        self.ends: dict[int, np.ndarray] = {}

    def event(self, kind: str, data: dict) -> None:
        if kind == "step" and self.runner is not None:
            self.starts[data["index"]] = self.runner.world.q.copy()

    def end(self, rep) -> None:
        if self.runner is not None:
            self.ends[rep.index] = self.runner.world.q.copy()


def rest_to_rest_s(distance: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """The slowest joint's time-optimal rest-to-rest time for these distances (trapezoid or triangle)."""
    d = np.abs(distance)
    tri = d < v * v / a
    t = np.where(tri, 2.0 * np.sqrt(d / a), d / v + v / a)
    return float(np.max(t)) if len(t) else 0.0


def run(args):
    names = [t.strip() for t in args.tasks.split(",") if t.strip()] or sorted(p.stem for p in (PROJECT / "tasks").glob("*.task"))
    figures: dict[str, float] = {}
    seed = args.seed or 1
    rows = []
    by_strategy: dict[str, list[float]] = {}
    with Progress(len(names), "motion benchmark") as bar:
        for name in names:
            task = load_task(PROJECT / "tasks" / f"{name}.task")
            spec = task.spec
            rec = _Recorder()
            runner = Runner(task, RunSettings(seed=seed), on_step=rec.end, on_event=rec.event)
            rec.runner = runner
            report = runner.run()
            starts, ends = rec.starts, rec.ends
            bound = motion = 0.0
            for s in report.steps:
                if s.index not in starts or s.index not in ends:
                    continue
                b = rest_to_rest_s(ends[s.index] - starts[s.index], spec.velocity, spec.acceleration)
                bound += b
                motion += s.execution_s
                by_strategy.setdefault(s.strategy, [0.0, 0.0])
                by_strategy[s.strategy][0] += s.execution_s
                by_strategy[s.strategy][1] += b
            ratio = motion / bound if bound > 0 else math.nan
            figures[f"{name}.motion_s"] = motion
            figures[f"{name}.lower_bound_s"] = bound
            figures[f"{name}.ratio"] = ratio
            rows.append((name, report.success, motion, bound, ratio))
            bar.advance(note=name)
    print(f"motion benchmark, seed {seed}, timing: segments (rest to rest on every straight piece)")
    print(f"  {'task':12s} {'result':8s} {'motion [s]':>10s} {'lower bound [s]':>16s} {'ratio':>6s}")
    for name, ok, motion, bound, ratio in rows:
        print(f"  {name:12s} {'success' if ok else 'FAILED':8s} {motion:10.2f} {bound:16.2f} {ratio:6.2f}")
    tm, tb = sum(r[2] for r in rows), sum(r[3] for r in rows)
    figures["total.motion_s"], figures["total.lower_bound_s"] = tm, tb
    figures["total.ratio"] = tm / tb if tb else math.nan
    print(f"  {'all':12s} {'':8s} {tm:10.2f} {tb:16.2f} {tm / tb if tb else math.nan:6.2f}")
    for k, (m, b) in sorted(by_strategy.items()):
        figures[f"strategy.{k}.ratio"] = m / b if b else math.nan
        print(f"  strategy {k:12s} motion {m:8.2f} s, lower bound {b:8.2f} s, ratio {m / b if b else math.nan:5.2f}")
    print("  every corner of every path is a stop with this timing (continuous timing is issue 11)")
    return figures, {}

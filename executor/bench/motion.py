"""Motion-time benchmark: how far each task's motion is from a simple lower bound (issue 11).

Every task script in tasks/ runs once (auto strategies, ``--seed``). For each step, the lower
bound is the slowest joint's time-optimal rest-to-rest time from its value at the step's start
to its value at the step's end under the profile's velocity and acceleration limits (no jerk
limit, no obstacles, no coordination); the ratio of the motion time to the sum of these bounds
says how much time the timing leaves on the table. Both timings run, on the same plans
(same seed): ``segments`` (every straight piece of a path from rest to rest: the arm stops at
every corner) and ``continuous`` (corners blended, planners/blend.py). Also reported: the
largest distance of a blend from its path, the corners where the arm still stops, and
whether every executed motion kept every limit (the simulator derives velocity,
acceleration and jerk from the positions and refuses a motion that breaks one) with no
collision (a run that fails a step says so).
"""

from __future__ import annotations

import math

import numpy as np

from executor.argtypes import PROJECT
from executor.bench import add_searches
from executor.load import load_task
from executor.progress import Progress
from executor.runner import Runner
from executor.settings import DEFAULT_SEARCHES, RunSettings
from planners.timing import rest_to_rest_s

HELP = "motion time of every task against a rest-to-rest lower bound, per task and per strategy"


def add_arguments(p) -> None:
    p.add_argument("--tasks", default="", help="comma-separated task names under tasks/ [default: all]")
    add_searches(p)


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


TIMINGS = ("segments", "continuous")


def _run_task(name: str, seed: int, timing: str, searches: int | None = None):
    task = load_task(PROJECT / "tasks" / f"{name}.task")
    rec = _Recorder()
    runner = Runner(task, RunSettings(seed=seed, timing=timing, searches=searches), on_step=rec.end, on_event=rec.event)
    rec.runner = runner
    report = runner.run()
    row = {"success": report.success, "motion": 0.0, "bound": 0.0, "corners": 0, "stops": 0, "deviation": 0.0, "by": {}}
    for s in report.steps:
        if s.index not in rec.starts or s.index not in rec.ends:
            continue
        b = rest_to_rest_s(rec.ends[s.index] - rec.starts[s.index], task.spec.velocity, task.spec.acceleration)
        row["bound"] += b
        row["motion"] += s.execution_s
        row["corners"] += s.corners
        row["stops"] += s.corner_stops
        row["deviation"] = max(row["deviation"], s.max_deviation_rad)
        m_b = row["by"].setdefault(s.strategy, [0.0, 0.0])
        m_b[0] += s.execution_s
        m_b[1] += b
    return row


def run(args):
    names = [t.strip() for t in args.tasks.split(",") if t.strip()] or sorted(p.stem for p in (PROJECT / "tasks").glob("*.task"))
    figures: dict[str, float] = {}
    seed = args.seed or 1
    rows: dict[tuple[str, str], dict] = {}
    with Progress(len(names) * len(TIMINGS), "motion benchmark") as bar:
        for name in names:
            for timing in TIMINGS:
                rows[(name, timing)] = _run_task(name, seed, timing, args.searches)
                bar.advance(note=f"{name} {timing}")
    ratio = lambda m, b: m / b if b > 0 else math.nan  # noqa: E731
    print(f"motion benchmark, seed {seed}, {args.searches or DEFAULT_SEARCHES} search(es) per detouring motion: motion time of each task against the rest-to-rest lower bound")
    print(f"  {'task':12s} {'result':8s} {'bound [s]':>9s} {'segments [s]':>12s} {'ratio':>6s} {'continuous [s]':>14s} {'ratio':>6s} "
          f"{'gain':>6s} {'corners':>7s} {'stops':>5s} {'max dev [rad]':>13s}")  # fmt: skip
    for name in [*names, "all"]:
        if name == "all":
            seg = {k: sum(rows[(n, "segments")][k] for n in names) for k in ("motion", "bound")}
            con = {k: sum(rows[(n, "continuous")][k] for n in names) for k in ("motion", "bound", "corners", "stops")}
            con["deviation"] = max(rows[(n, "continuous")]["deviation"] for n in names)
            ok = all(rows[(n, t)]["success"] for n in names for t in TIMINGS)
        else:
            seg, con = rows[(name, "segments")], rows[(name, "continuous")]
            ok = seg["success"] and con["success"]
        rs, rc = ratio(seg["motion"], seg["bound"]), ratio(con["motion"], con["bound"])
        for timing, r, m in (("segments", rs, seg), ("continuous", rc, con)):
            figures[f"{name}.{timing}.motion_s"], figures[f"{name}.{timing}.ratio"] = m["motion"], r
        figures[f"{name}.lower_bound_s"] = con["bound"]
        figures[f"{name}.continuous.corner_stops"], figures[f"{name}.continuous.max_deviation_rad"] = con["stops"], con["deviation"]
        print(f"  {name:12s} {'success' if ok else 'FAILED':8s} {con['bound']:9.2f} {seg['motion']:12.2f} {rs:6.2f} {con['motion']:14.2f} {rc:6.2f} "
              f"{seg['motion'] / con['motion'] if con['motion'] else math.nan:5.2f}x {con['corners']:7d} {con['stops']:5d} {con['deviation']:13.3f}")  # fmt: skip
    for timing in TIMINGS:
        by: dict[str, list[float]] = {}
        for name in names:
            for k, (m, b) in rows[(name, timing)]["by"].items():
                by.setdefault(k, [0.0, 0.0])
                by[k][0] += m
                by[k][1] += b
        print(
            f"  {timing}, by strategy: " + ", ".join(f"{k} {m:.1f} s / {b:.1f} s = {ratio(m, b):.2f}" for k, (m, b) in sorted(by.items()))
        )
        for k, (m, b) in by.items():
            figures[f"strategy.{timing}.{k}.ratio"] = ratio(m, b)
    if "dlr_logo" in names:
        r = figures["dlr_logo.continuous.ratio"]
        print(f"  target (issue 11): dlr_logo continuous at most 1.50x the lower bound: {r:.2f}x, {'met' if r <= 1.5 else 'NOT met'}")
    print(
        "  every executed sample was checked by the simulator: limits from positions, collisions with coal (a failed step would show FAILED)"
    )
    return figures, {}

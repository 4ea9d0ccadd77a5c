"""Whole-task benchmark: each task script run once per strategy, side by side.

The thesis compared its strategies on whole scenarios (tables 5.3/5.4 for the 22
cubes, 5.6 for the crossing, 6.1 for the DLR logo); this runs our tasks the same way:
`auto` (fig. 5.9) and every two-arm step forced `joint`, `parallel`, `sequential`.
A forced strategy that cannot work (crossed targets behind the wall) fails honestly.
"""

from __future__ import annotations

from executor.argtypes import PROJECT
from executor.bench import add_searches
from executor.load import load_task
from executor.progress import Progress
from executor.runner import Runner
from executor.settings import RunSettings

HELP = "whole tasks per strategy: success, planning and motion totals"
TASKS = ("dlr_logo", "cubes_22", "crossing")
STRATEGIES = ("auto", "joint", "parallel", "sequential")
# thesis figures for the same runs [s]: 6.1 whole DLR logo task, 5.4 22 cubes (2 x 7 DOF
# with wall / 14 DOF with wall, 60 s deadline), 5.6 crossing per pair (14 DOF / 2 x 7)
THESIS = {
    "dlr_logo.auto.total_s": 483.5,
    "cubes_22.parallel.total_s": 423.4,
    "cubes_22.joint.total_s": 595.64,
    "crossing.joint.planning_s": 19.48,
    "crossing.joint.motion_s": 3.89,
    "crossing.sequential.planning_s": 14.73,
    "crossing.sequential.motion_s": 7.45,
}


def add_arguments(p) -> None:
    p.add_argument(
        "--tasks",
        default="",
        help=f"comma-separated task names under tasks/ (e.g. panda/cubes) [default: {','.join(TASKS)}; with --robot, every task of that robot]",
    )
    p.add_argument("--robot", default="", help="the tasks under tasks/ whose scene names this robot (e.g. panda_dual)")
    p.add_argument("--strategies", default=",".join(STRATEGIES), help=f"comma-separated [default: {','.join(STRATEGIES)}]")
    p.add_argument(
        "--repeat",
        type=int,
        default=1,
        metavar="N",
        help="run each task and strategy N times: planning is then the median (wall-clock time on a shared "
        "machine is noisy), its range printed beside it; the same seed must give the same motion [default: 1]",
    )
    p.add_argument(
        "--search",
        choices=("ompl", "compiled"),
        default="ompl",
        help="the planner's search: OMPL's RRT-Connect, or RRT-Connect and the smoother compiled beside the fast core [default: ompl]",
    )
    add_searches(p)


def run(args):
    from executor.errors import UsageError

    tasks = [t.strip() for t in args.tasks.split(",") if t.strip()] or (_tasks_of(args.robot) if args.robot else list(TASKS))
    if not tasks:
        raise UsageError(f"no task under tasks/ runs on robot {args.robot!r}")
    strategies = [s.strip() for s in args.strategies.split(",") if s.strip()]
    for s in strategies:
        if s not in STRATEGIES:
            raise UsageError(f"unknown strategy {s!r}; available: {', '.join(STRATEGIES)}")
    for t in tasks:
        if not (PROJECT / "tasks" / f"{t}.task").is_file():
            raise UsageError(f"no task tasks/{t}.task; available: {', '.join(_task_names())}")
    if args.repeat < 1:
        raise UsageError(f"--repeat must be at least 1, got {args.repeat}")
    figures: dict[str, float] = {}
    rows = []
    seed = args.seed or 1
    with Progress(len(tasks) * len(strategies) * args.repeat, "task benchmark") as bar:
        for t in tasks:
            task = load_task(PROJECT / "tasks" / f"{t}.task")
            for s in strategies:
                key = f"{t}.{s}"
                report, tot, spread = _repeated(task, RunSettings(seed=seed, strategy=s, search=args.search, searches=args.searches), args.repeat, key, bar)
                figures[f"{key}.planning_min_s"], figures[f"{key}.planning_max_s"] = spread
                figures[f"{key}.success"] = float(report.success)
                figures[f"{key}.steps_done"] = float(len(report.steps))
                figures[f"{key}.planning_s"] = tot["planning_s"]
                figures[f"{key}.motion_s"] = tot["execution_s"]
                figures[f"{key}.total_s"] = tot["planning_s"] + tot["execution_s"]
                figures[f"{key}.collisions"] = float(tot["collisions"])
                used = ", ".join(f"{k} {v['steps']}" for k, v in tot["by_strategy"].items() if v["steps"])
                fail = next((st for st in report.steps if st.status != "ok"), None)
                rows.append((t, s, report.success, len(report.steps), len(task.graph.steps), tot, used, fail, spread))
    robot = f", robot {args.robot}" if args.robot else ""
    runs = f", planning the median of {args.repeat} runs (range in brackets)" if args.repeat > 1 else ""
    print(f"task benchmark, seed {seed}{robot}: planning and motion totals per strategy (thesis 5.3/5.4, 5.6, 6.1){runs}")
    print(
        f"{'task':14s} {'strategy':10s} {'result':8s} {'steps':>7s} {'plan [s]':>9s} {'motion [s]':>10s} {'total [s]':>9s}  thesis total  strategies used"
    )
    for t, s, ok, done, n, tot, used, fail, (lo, hi) in rows:
        th = THESIS.get(f"{t}.{s}.total_s")
        thesis = f"{th:8.1f} s" if th else " " * 10
        span = f"  [{lo:.2f}-{hi:.2f}]" if args.repeat > 1 else ""
        print(
            f"{t:14s} {s:10s} {'success' if ok else 'FAILED':8s} {done:3d}/{n:<3d} {tot['planning_s']:9.2f} {tot['execution_s']:10.2f} {tot['planning_s'] + tot['execution_s']:9.1f}  {thesis}  {used}{span}"
        )
        if fail is not None:
            print(f"{'':21s}step {fail.index} (line {fail.line}): {fail.message[:110]}")
    return figures, THESIS


def _repeated(task, settings: RunSettings, repeat: int, key: str, bar):
    """``repeat`` runs of one task and strategy: (the last report, its totals with the median
    planning time, (least, most) planning). The same seed must give the same motion."""
    import statistics

    planning, motions = [], set()
    for _ in range(repeat):
        report = Runner(task, settings).run()
        tot = report.totals()
        planning.append(tot["planning_s"])
        motions.add(round(tot["execution_s"], 9))
        bar.advance(note=key)
    if len(motions) > 1:
        print(f"warning: {key}: the same seed gave different motion totals: {sorted(motions)}")
    return report, {**tot, "planning_s": statistics.median(planning)}, (min(planning), max(planning))


def _task_names() -> list[str]:
    root = PROJECT / "tasks"
    return sorted(str(p.relative_to(root).with_suffix("")) for p in root.rglob("*.task"))


def _tasks_of(robot: str) -> list[str]:
    """The task scripts under tasks/ whose scene's robot is ``robot``."""
    from robots.scene import load_scene

    out = []
    for name in _task_names():
        text = (PROJECT / "tasks" / f"{name}.task").read_text(encoding="utf-8")
        scene = next((line.split('"')[1] for line in text.splitlines() if line.strip().startswith("scene ")), None)
        if scene and load_scene((PROJECT / "tasks" / name).parent / scene).robot == robot:
            out.append(name)
    return out

"""plan-task on seeded random goals (issue 23): CP-SAT against the nearest-pairs-first baseline.

Each goal is made by this command: N cubes (10-30) at random points of a 0.12 m grid over the
three tables of the DLR logo's scene (the main table and both side tables; a hand needs
~0.09 m beside a cube), N slots at other random points, "fill every slot with the cubes". A goal that cannot be reached -- a cube or slot no arm reaches, or slots
that only cubes of the other arm could fill (they would have to change hands, which
plan-task does not plan yet) -- is drawn again, and the number of redraws is printed. Per goal: the CP-SAT script and the
baseline's, each validated and run in the kinematic simulator; printed side by side:
success, executed motion, the validated prediction against it, the lower bound and the gap,
and planning time.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

import numpy as np
import yaml

from executor.argtypes import PROJECT, positive_int

HELP = "plan-task on seeded random goals of 10-30 cubes: CP-SAT against the nearest-pairs-first baseline, executed"
SPACING_M = 0.12
AREAS = {  # x range, y range [m] of the grid on each table's top: where the DLR logo's cubes and slots lie
    "table": ((0.50, 0.86), (-0.52, 0.52)),  # (the side tables' parts beside the main table's corners left out)
    "side_table_left": ((0.14, 0.74), (0.70, 0.82)),  # (y 0.94 is out of reach beyond x 0.4)
    "side_table_right": ((0.14, 0.74), (-0.82, -0.70)),
}


def add_arguments(p) -> None:
    p.add_argument("--goals", type=positive_int, default=20, help="random goals [default: 20]")
    p.add_argument("--min-cubes", type=positive_int, default=10, help="[default: 10]")
    p.add_argument(
        "--max-cubes",
        type=positive_int,
        default=30,
        help="[default: 30: the reachable 0.12 m grid of these tables has 60 points for the starts and the slots; the issue's 40 needs 80]",
    )


def _grid(tables=AREAS) -> list[tuple[float, float]]:
    pts = []
    for (x0, x1), (y0, y1) in (AREAS[t] for t in tables):
        for x in np.arange(x0, x1 + 1e-9, SPACING_M):
            for y in np.arange(y0, y1 + 1e-9, SPACING_M):
                pts.append((round(float(x), 3), round(float(y), 3)))
    return sorted(set(pts))


def make_goal(folder: Path, k: int, n: int, rng: np.random.Generator) -> Path:
    """Goal k: a scene with n cubes and n slots at random grid points, and its goal file."""
    base = yaml.safe_load((PROJECT / "tasks" / "scenes" / "dlr_logo.yaml").read_text())
    pts = _grid()
    pick = rng.permutation(len(pts))[: 2 * n]
    starts, targets = [pts[i] for i in pick[:n]], [pts[i] for i in pick[n:]]
    base.update(name=f"random_goal_{k}", description=f"plan-task bench goal {k}: {n} cubes")
    base["objects"] = [{"name": f"cube_{i + 1}", "type": "cube", "pose": {"x": x, "y": y, "z": 0.766, "yaw": round(float(rng.uniform(0, 90)), 1)}}
                       for i, (x, y) in enumerate(starts)]  # fmt: skip
    base["slots"] = [{"name": f"S{i + 1}", "pose": {"x": x, "y": y, "z": 0.766}} for i, (x, y) in enumerate(targets)]
    scene = folder / f"goal_{k}_scene.yaml"
    scene.write_text(yaml.safe_dump(base, sort_keys=False))
    goal = folder / f"goal_{k}.yaml"
    goal.write_text(yaml.safe_dump({"scene": scene.name, "start": base.get("start"), "fill": [{"slots": "S*", "objects": "cube_*"}]}))
    return goal


def _run(script: Path) -> dict:
    from executor.load import load_task
    from executor.runner import Runner
    from executor.settings import RunSettings

    report = Runner(load_task(script), RunSettings(seed=1)).run()
    t = report.totals()
    return {"success": report.success, "motion_s": t["execution_s"], "collisions": t["collisions"],
            "parallel": t["by_strategy"]["parallel"]["steps"], "steps": len(report.steps)}  # fmt: skip


def run(args):
    from executor.progress import Progress
    from executor.taskplan.goal import GoalError
    from executor.taskplan.script import plan_task

    rng = np.random.default_rng(args.seed or 1)
    rows = []
    redraws = 0
    with tempfile.TemporaryDirectory(prefix="bimanual-plantask-") as tmp, Progress(args.goals, "plan-task benchmark") as bar:
        folder = Path(tmp)
        for k in range(1, args.goals + 1):
            n = int(rng.integers(args.min_cubes, args.max_cubes + 1))
            for _attempt in range(6):
                goal = make_goal(folder, k, n, rng)
                try:
                    planned = {
                        name: plan_task(goal, folder / f"goal_{k}_{name}.task", baseline=(name == "baseline"))
                        for name in ("CP-SAT", "baseline")
                    }
                    break
                except GoalError as exc:
                    if "no arm" not in str(exc) and "no assignment reaches" not in str(exc):
                        raise
                    redraws += 1
            else:
                rows.append({"goal": k, "cubes": n, "skipped": True})
                bar.advance(note=f"goal {k} skipped")
                continue
            row = {"goal": k, "cubes": n, "skipped": False}
            for name, r in planned.items():
                script = folder / f"goal_{k}_{name}.task"
                script.write_text(r.text)
                ran = _run(script)
                row[name] = {
                    **ran,
                    "predicted_s": r.predicted_s,
                    "bound_s": r.plan.lower_bound_s,
                    "plan_s": r.timings["total_s"],
                    "rounds": r.rounds,
                }
            rows.append(row)
            bar.advance(note=f"goal {k}: {n} cubes")
    return _summary(rows, args, redraws), {}


def _summary(rows: list[dict], args, redraws: int) -> dict:
    """The benchmark's table, one row per goal, and its figures."""
    figures: dict = {}
    done = [r for r in rows if not r["skipped"]]
    print(f"plan-task benchmark: {len(done)} random goals of {args.min_cubes}-{args.max_cubes} cubes over the three tables (seed {args.seed or 1}); "
          f"executed in the kinematic simulator; {redraws} goals drawn again (a cube or slot out of reach, or cubes that would have to change hands)")  # fmt: skip
    print(f"  {'goal':>4s} {'cubes':>5s} | {'CP-SAT: ok':>10s} {'motion':>7s} {'pred.':>6s} {'err':>5s} {'bound':>6s} {'gap':>5s} {'plan':>6s} | "
          f"{'baseline: ok':>12s} {'motion':>7s} | {'CP-SAT vs baseline':>18s}")  # fmt: skip
    for r in rows:
        if r["skipped"]:
            print(f"  {r['goal']:4d} {r['cubes']:5d} | no reachable goal drawn in 6 tries")
            continue
        c, b = r["CP-SAT"], r["baseline"]
        err = c["predicted_s"] / c["motion_s"] - 1 if c["motion_s"] else float("nan")
        gap = c["motion_s"] / c["bound_s"] - 1 if c["bound_s"] else float("nan")
        print(f"  {r['goal']:4d} {r['cubes']:5d} | {'yes' if c['success'] else 'NO':>10s} {c['motion_s']:6.1f}s {c['predicted_s']:5.1f}s {err:+5.0%} "
              f"{c['bound_s']:5.1f}s {gap:+5.0%} {c['plan_s']:5.1f}s | {'yes' if b['success'] else 'NO':>12s} {b['motion_s']:6.1f}s | "
              f"{c['motion_s'] / b['motion_s'] - 1:+17.0%}")  # fmt: skip
    if done:
        c = [r["CP-SAT"] for r in done]
        b = [r["baseline"] for r in done]
        ok = sum(x["success"] and x["collisions"] == 0 for x in c)
        within15 = sum(abs(x["predicted_s"] / x["motion_s"] - 1) <= 0.15 for x in c if x["motion_s"])
        within10 = sum(x["motion_s"] <= 1.10 * x["bound_s"] for x in c)
        shorter = statistics.fmean(1 - x["motion_s"] / y["motion_s"] for x, y in zip(c, b, strict=True) if y["motion_s"])
        figures.update(goals=len(done), success=ok, predicted_within_15=within15, within_10_of_bound=within10, mean_shorter_than_baseline=shorter,
                       plan_s_median=statistics.median(x["plan_s"] for x in c))  # fmt: skip
        print(f"  CP-SAT: {ok} of {len(done)} validated and ran to success with 0 collisions; prediction within 15 % of the executed motion on "
              f"{within15}; within 10 % of the lower bound on {within10} (the issue asks >= 80 %); on average {shorter:+.1%} shorter than the "
              f"baseline (asks >= 15 %); planning median {figures['plan_s_median']:.1f} s")  # fmt: skip
    return figures

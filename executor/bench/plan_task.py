"""plan-task on seeded random goals (issue 23): CP-SAT against the nearest-pairs-first baseline.

Each goal is made by this command: N cubes (10-40) of two colours at random points of a 0.12 m
grid over the three tables of the DLR logo's scene (the main table and both side tables; a
hand needs ~0.09 m beside a cube; ``--scene``: another scene's supports, e.g. the dual Panda's
table), N slots (as many per colour as its cubes) at other random points -- where the 60 points
do not hold 2 N, the rest of the slots lie where cubes of the other colour stand, which must
then leave first --, "fill each colour's slots with its cubes". A goal that cannot be reached
-- a cube or slot no arm reaches, or no assignment covering every slot (plan-task hands cubes
over or puts them down for the other hand where the slots need it) -- is drawn again, and the
number of redraws is printed. Per goal: the CP-SAT script and the baseline's, each validated
and run in the kinematic simulator (a baseline that finds no script that validates is said so
and left out of the comparison); printed side by side: success, executed motion, the validated
prediction against it, the lower bound and the gap, and planning time.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

import numpy as np
import yaml

from executor.argtypes import PROJECT, positive_int
from executor.bench import add_searches
from executor.errors import InputError

HELP = "plan-task on seeded random goals of 10-40 cubes in two colours: CP-SAT against the nearest-pairs-first baseline, executed"
SPACING_M = 0.12
AREAS = {  # x range, y range [m] of the grid on each table's top: where the DLR logo's cubes and slots lie
    "table": ((0.50, 0.86), (-0.52, 0.52)),  # (the side tables' parts beside the main table's corners left out)
    "side_table_left": ((0.14, 0.74), (0.70, 0.82)),  # (y 0.94 is out of reach beyond x 0.4)
    "side_table_right": ((0.14, 0.74), (-0.82, -0.70)),
}


DEFAULT_SCENE = PROJECT / "tasks" / "scenes" / "dlr_logo.yaml"
EDGE_M = 0.10  # another scene's grid: over each support's top, this far inside its edges


def add_arguments(p) -> None:
    p.add_argument("--goals", type=positive_int, default=20, help="random goals [default: 20]")
    add_searches(p)
    p.add_argument(
        "--scene",
        default=str(DEFAULT_SCENE),
        help="the scene whose robot, start and supports the goals use (its own objects and slots are replaced); on another "
        "scene than the default the grid covers every support's top, 0.10 m inside its edges, e.g. "
        "tasks/scenes/panda/logo.yaml --min-cubes 4 --max-cubes 10 for the dual Panda at its scale [default: the DLR logo's scene]",
    )
    p.add_argument("--min-cubes", type=positive_int, default=10, help="[default: 10]")
    p.add_argument("--colours", type=int, choices=(1, 2), default=2,
                   help="2: red and blue cubes, each colour to its own slots (beyond 30 cubes some slots lie on cubes of the other "
                   "colour); 1: any cube to any slot, as before 2026-12-22 (at most 30 cubes here) [default: 2]")  # fmt: skip
    p.add_argument("--keep", metavar="DIR", help="write the goals, their scenes and both scripts of each into DIR (kept) instead of a temporary folder")
    p.add_argument(
        "--max-cubes",
        type=positive_int,
        default=40,
        help="[default: 40: the reachable 0.12 m grid of these tables has 60 points; beyond 30 cubes some slots lie where "
        "cubes of the other colour stand at the start, which must leave first]",
    )


def _areas(scene_file: Path) -> dict:
    """Where the grid lies on each support: AREAS for the default scene, else each support's
    top (axis-aligned boxes) EDGE_M inside its edges."""
    if Path(scene_file).resolve() == DEFAULT_SCENE.resolve():
        return AREAS
    from robots.scene import load_scene

    out = {}
    for sup in load_scene(scene_file).supports:
        (x, y, _), (sx, sy) = sup.pose.position, sup.size[:2]
        out[sup.name] = ((x - sx / 2 + EDGE_M, x + sx / 2 - EDGE_M), (y - sy / 2 + EDGE_M, y + sy / 2 - EDGE_M))
    return out


def _grid(areas=AREAS) -> list[tuple[float, float]]:
    pts = []
    for (x0, x1), (y0, y1) in areas.values():
        for x in np.arange(x0, x1 + 1e-9, SPACING_M):
            for y in np.arange(y0, y1 + 1e-9, SPACING_M):
                pts.append((round(float(x), 3), round(float(y), 3)))
    return sorted(set(pts))


PREFIX = {"red": "R", "blue": "B", "cube": "S"}  # a colour's cubes and its slots' names


def make_goal(folder: Path, k: int, n: int, rng: np.random.Generator, scene_file: Path = DEFAULT_SCENE, colours: int = 2) -> Path:
    """Goal k: n cubes of two colours (red_*, blue_*, every other one) at random grid points and
    n slots (R*, B*: as many of each colour as its cubes), "fill each colour's slots with its
    cubes". The slots lie at the other grid points; where there are fewer than n of those, the
    rest lie where cubes of the other colour stand at the start -- the goal's order then
    matters: such a cube must leave before its spot's new cube arrives. ``colours`` 1: cube_*
    into S* (any cube to any slot; the slots never where a cube stands)."""
    base = _base(scene_file)
    pts = _grid(_areas(scene_file))
    overlap = max(0, 2 * n - len(pts))
    if n > len(pts) or (overlap + 1) // 2 > n // 2 or (overlap and colours == 1):
        raise InputError(f"{n} cubes in {colours} colour(s) on {len(pts)} grid points of {scene_file}: ask for fewer (--max-cubes)")
    z = _top(scene_file)
    pick = rng.permutation(len(pts))
    starts, free = [pts[i] for i in pick[:n]], [pts[i] for i in pick[n : 2 * n]]
    names = ("red", "blue") if colours == 2 else ("cube",)
    colour = [names[i % len(names)] for i in range(n)]
    slots = [("blue" if colour[i] == "red" else "red", starts[i]) for i in range(overlap)]  # on a cube of the other colour
    for c in names:
        slots += [(c, None)] * (colour.count(c) - sum(sc == c for sc, _ in slots))
    slots[overlap:] = [(c, free[i]) for i, (c, _) in enumerate(slots[overlap:])]
    base.update(name=f"random_goal_{k}", description=f"plan-task bench goal {k}: {n} cubes" + (", each colour to its slots" if colours == 2 else ""))
    count = dict.fromkeys(names, 0)
    base["objects"] = []
    for c, (x, y) in zip(colour, starts, strict=True):
        count[c] += 1
        base["objects"].append({"name": f"{c}_{count[c]}", "type": "cube", "pose": {"x": x, "y": y, "z": z, "yaw": round(float(rng.uniform(0, 90)), 1)}})
    count = dict.fromkeys(names, 0)
    base["slots"] = []
    for c, (x, y) in slots:
        count[c] += 1
        base["slots"].append({"name": f"{PREFIX[c]}{count[c]}", "pose": {"x": x, "y": y, "z": z}})
    scene = folder / f"goal_{k}_scene.yaml"
    scene.write_text(yaml.safe_dump(base, sort_keys=False))
    goal = folder / f"goal_{k}.yaml"
    fill = [{"slots": f"{PREFIX[c]}*", "objects": f"{c}_*"} for c in names]
    goal.write_text(yaml.safe_dump({"scene": scene.name, "start": base.get("start"), "fill": fill}))
    return goal


def _base(scene_file: Path) -> dict:
    """The scene a goal's scene is made from, with the robot's own virtual wall: the thesis
    scenes keep the thesis' 0.65 x 0.7 m wall on the table, which an arm reaching high can pass
    over (robots/<robot>/profile.yaml, collision.wall)."""
    base = yaml.safe_load(Path(scene_file).read_text())
    if isinstance(base.get("wall"), dict):
        base["wall"] = {k: v for k, v in base["wall"].items() if k not in ("center", "size")}
    return base


def _top(scene_file: Path) -> float:
    """The supports' top (the goals' cubes stand on it)."""
    from robots.scene import load_scene

    return round(max(sup.top_z() for sup in load_scene(scene_file).supports), 4)


def _run(script: Path, planned, searches: int) -> dict:
    """Run the script; with, per kind of step (its validated strategy and its operation), the
    validated prediction's motion and the executed one summed over the steps that ran."""
    from executor.load import load_task
    from executor.runner import Runner
    from executor.settings import RunSettings
    from executor.taskplan.script import step_kind

    report = Runner(load_task(script), RunSettings(seed=1, searches=searches)).run()
    t = report.totals()
    problem = next((f"line {s.line}: {s.message}" for s in report.steps if s.status != "ok"), "")
    kinds: dict[str, list[float]] = {}
    for s in report.steps:
        if s.status == "ok" and s.index < len(planned.predictions):
            got = kinds.setdefault(step_kind(planned.predictions[s.index]), [0.0, 0.0, 0])
            got[0] += planned.per_step_s[s.index]
            got[1] += s.execution_s
            got[2] += 1
    return {"success": report.success, "motion_s": t["execution_s"], "collisions": t["collisions"],
            "parallel": t["by_strategy"]["parallel"]["steps"], "steps": len(report.steps), "problem": problem, "kinds": kinds}  # fmt: skip


def run(args):
    from executor.progress import Progress
    from executor.taskplan.goal import GoalError, Unreachable
    from executor.taskplan.script import plan_task

    rows = []
    redraws = 0
    with tempfile.TemporaryDirectory(prefix="bimanual-plantask-") as tmp, Progress(args.goals, "plan-task benchmark") as bar:
        folder = Path(args.keep or tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for k in range(1, args.goals + 1):
            # goal k's own stream: the same goals whatever the planner did with the ones before
            # (a redraw used to shift every later goal, so two variants compared other goals)
            rng = np.random.default_rng([args.seed or 1, k])
            n = int(rng.integers(args.min_cubes, args.max_cubes + 1))
            for _attempt in range(6):
                goal = make_goal(folder, k, n, rng, Path(args.scene), args.colours)
                try:
                    planned = {"CP-SAT": plan_task(goal, folder / f"goal_{k}_CP-SAT.task")}
                except Unreachable:  # (a mistake in the goal is raised: a bug of make_goal's)
                    redraws += 1
                    continue
                try:  # the baseline may find no script that validates where CP-SAT did: its row says so
                    planned["baseline"] = plan_task(goal, folder / f"goal_{k}_baseline.task", baseline=True)
                except GoalError as exc:
                    planned["baseline"] = str(exc).split(": ", 1)[-1]
                break
            else:
                rows.append({"goal": k, "cubes": n, "skipped": True})
                bar.advance(note=f"goal {k} skipped")
                continue
            row = {"goal": k, "cubes": n, "skipped": False}
            for name, r in planned.items():
                if isinstance(r, str):
                    row[name] = {"failed": r}
                    continue
                script = folder / f"goal_{k}_{name}.task"
                script.write_text(r.text)
                ran = _run(script, r, args.searches)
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
    print(f"plan-task benchmark: {len(done)} random goals of {args.min_cubes}-{args.max_cubes} cubes in {args.colours} colour(s) on the supports of {Path(args.scene).name} (seed {args.seed or 1}); "
          f"executed in the kinematic simulator; {redraws} goals drawn again (a cube or slot out of reach, or no assignment covering every slot)")  # fmt: skip
    print(f"  {'goal':>4s} {'cubes':>5s} | {'CP-SAT: ok':>10s} {'motion':>7s} {'pred.':>6s} {'err':>5s} {'bound':>6s} {'gap':>5s} {'plan':>6s} | "
          f"{'baseline: ok':>12s} {'motion':>7s} | {'CP-SAT vs baseline':>18s}")  # fmt: skip
    for r in rows:
        if r["skipped"]:
            print(f"  {r['goal']:4d} {r['cubes']:5d} | no reachable goal drawn in 6 tries")
            continue
        c, b = r["CP-SAT"], r["baseline"]
        err = c["predicted_s"] / c["motion_s"] - 1 if c["motion_s"] else float("nan")
        gap = c["motion_s"] / c["bound_s"] - 1 if c["bound_s"] else float("nan")
        line = (f"  {r['goal']:4d} {r['cubes']:5d} | {'yes' if c['success'] else 'NO':>10s} {c['motion_s']:6.1f}s {c['predicted_s']:5.1f}s {err:+5.0%} "
                f"{c['bound_s']:5.1f}s {gap:+5.0%} {c['plan_s']:5.1f}s | ")  # fmt: skip
        if "failed" in b:
            print(line + f"no script: {b['failed']}")
        else:
            print(line + f"{'yes' if b['success'] else 'NO':>12s} {b['motion_s']:6.1f}s | {c['motion_s'] / b['motion_s'] - 1:+17.0%}")
        for name, x in (("CP-SAT", c), ("baseline", b)):
            if x.get("problem"):
                print(f"{'':13s}{name}'s run stopped at {x['problem'][:160]}")
    if done:
        c = [r["CP-SAT"] for r in done]
        # compared where both ran to success: a run that stopped early moved less
        pairs = [(r["CP-SAT"], r["baseline"]) for r in done if "failed" not in r["baseline"] and r["baseline"]["success"] and r["CP-SAT"]["success"]]
        ok = sum(x["success"] and x["collisions"] == 0 for x in c)
        within15 = sum(abs(x["predicted_s"] / x["motion_s"] - 1) <= 0.15 for x in c if x["motion_s"])
        within10 = sum(x["motion_s"] <= 1.10 * x["bound_s"] for x in c)
        shorter = statistics.fmean(1 - x["motion_s"] / y["motion_s"] for x, y in pairs if y["motion_s"]) if pairs else float("nan")
        figures["baseline_without_script"] = sum("failed" in r["baseline"] for r in done)
        figures["baseline_run_failed"] = sum("failed" not in r["baseline"] and not r["baseline"]["success"] for r in done)
        figures.update(goals=len(done), success=ok, predicted_within_15=within15, within_10_of_bound=within10, mean_shorter_than_baseline=shorter,
                       plan_s_median=statistics.median(x["plan_s"] for x in c))  # fmt: skip
        print(f"  CP-SAT: {ok} of {len(done)} validated and ran to success with 0 collisions; prediction within 15 % of the executed motion on "
              f"{within15}; within 10 % of the lower bound on {within10} (the issue asks >= 80 %); on average {shorter:+.1%} shorter than the "
              f"baseline on the {len(pairs)} goals where both ran to success (asks >= 15 %; the baseline found no script that validates on "
              f"{figures['baseline_without_script']}, its run stopped on {figures['baseline_run_failed']}); planning median "
              f"{figures['plan_s_median']:.1f} s")  # fmt: skip
        _kinds(done, figures)
    return figures


def _kinds(done: list[dict], figures: dict) -> None:
    """How each kind of step ran against its validated prediction, over both planners' runs: where
    the model errs (2026-12-22, Justin: joint places 1.3x, homes 0.8x, parallel grabs 0.9x --
    scaling each kind by its ratio made the goals' totals no better: 17 of 20 within 15 % on other
    goals than those it was measured on, against 20 without)."""
    total: dict[str, list[float]] = {}
    for r in done:
        for x in (r["CP-SAT"], r["baseline"]):
            for kind, (pred, ran, n) in x.get("kinds", {}).items():
                got = total.setdefault(kind, [0.0, 0.0, 0])
                got[0], got[1], got[2] = got[0] + pred, got[1] + ran, got[2] + n
    if not total:
        return
    print("  executed / predicted motion per kind of step (strategy and operation, both planners' runs; steps in brackets): " + ", ".join(f"{k} {ran / pred:.2f} ({n})" for k, (pred, ran, n) in sorted(total.items()) if pred > 0))  # fmt: skip
    figures.update({f"executed_over_predicted_{k.replace(' ', '_')}": ran / pred for k, (pred, ran, n) in total.items() if pred > 0})

"""plan-task's choice for objects that must change sides (issue 23), every way executed.

Each goal is made by this command (seeded): in the DLR logo's scene without its cubes (``--scene``:
another, e.g. the dual Panda's), one cube
on one arm's side (a point of a 0.12 m grid over the three tables, outside the shared band)
whose target lies on the other arm's side, and one cube for each arm that stays on its side.
The goal is planned four times -- ``--relay auto`` (the model's choice) and each way forced:
crossing (one arm carries it across alone), handover, put-down (in the middle, for the other
hand) -- and every script that validates is run in the kinematic simulator. The choice is
confirmed on a goal when no forced way ran shorter than the model's choice; a way that does
not validate, or that the model finds infeasible, is printed as such.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import yaml

from executor.argtypes import positive_int
from executor.bench import add_searches
from executor.bench.plan_task import DEFAULT_SCENE, _areas, _base, _grid, _run, _top

HELP = "plan-task's choice between crossing, hand-over and put-down for objects that change sides: every way executed"
WAYS = ("crossing", "handover", "put-down")
BAND_M = 0.2  # a cube or target counts as on an arm's side beyond this |y| [m] (the classifier's thresholds lie within it)
DRAWS = 8  # goals drawn until one plans with the model's choice


def add_arguments(p) -> None:
    p.add_argument("--goals", type=positive_int, default=5, help="random goals [default: 5]")
    add_searches(p)
    p.add_argument("--scene", default=str(DEFAULT_SCENE), help="the scene whose robot, start and supports the goals use, as for "
                   "bench plan-task (e.g. tasks/scenes/panda/logo.yaml) [default: the DLR logo's scene]")  # fmt: skip


def make_goal(folder: Path, k: int, rng: np.random.Generator, scene_file: Path = DEFAULT_SCENE) -> Path:
    """Goal k: one cube across (start on one side, target on the other), one staying per side."""
    base = _base(scene_file)
    pts = _grid(_areas(scene_file))
    z = _top(scene_file)
    side = {s: [p for p in pts if sgn * p[1] > BAND_M] for s, sgn in (("left", 1), ("right", -1))}
    giver = "left" if rng.random() < 0.5 else "right"
    receiver = "right" if giver == "left" else "left"
    picks = {s: [side[s][i] for i in rng.permutation(len(side[s]))[:3]] for s in side}
    across, across_to = picks[giver][0], picks[receiver][0]  # the cube across and its target
    stays = {s: (picks[s][1], picks[s][2]) for s in side}  # each arm's staying cube and its target
    cubes = [("cube_across", across)] + [(f"cube_{s}", stays[s][0]) for s in side]
    base.update(name=f"relay_goal_{k}", description=f"bench relays goal {k}: cube_across from the {giver} side to the {receiver} side")
    base["objects"] = [{"name": n, "type": "cube", "pose": {"x": x, "y": y, "z": z, "yaw": round(float(rng.uniform(0, 90)), 1)}}
                       for n, (x, y) in cubes]  # fmt: skip
    base["slots"] = [{"name": "across", "pose": {"x": across_to[0], "y": across_to[1], "z": z}}] + [
        {"name": f"stay_{s}", "pose": {"x": stays[s][1][0], "y": stays[s][1][1], "z": z}} for s in side
    ]
    scene = folder / f"relay_{k}_scene.yaml"
    scene.write_text(yaml.safe_dump(base, sort_keys=False))
    goal = folder / f"relay_{k}.yaml"
    place = {"cube_across": "across", **{f"cube_{s}": f"stay_{s}" for s in side}}
    goal.write_text(yaml.safe_dump({"scene": scene.name, "start": base.get("start"), "place": place}))
    return goal


def _way(result) -> str:
    """How the plan brings cube_across over: its relay's kind, else crossing."""
    for st in result.plan.steps:
        if st.relay is not None and st.relay.obj == "cube_across":
            return st.relay.how
    return "crossing"


def run(args):
    from executor.progress import Progress
    from executor.taskplan.goal import GoalError
    from executor.taskplan.script import plan_task

    rows = []
    with tempfile.TemporaryDirectory(prefix="bimanual-relays-") as tmp, Progress(args.goals, "relay benchmark") as bar:
        folder = Path(tmp)
        for k in range(1, args.goals + 1):
            # goal k's own stream: the same goals whatever the planner did with the ones before
            # (a redraw used to shift every later goal, so two variants compared other goals)
            rng = np.random.default_rng([args.seed or 1, k])
            for _ in range(DRAWS):
                goal = make_goal(folder, k, rng, Path(args.scene))
                try:
                    auto = plan_task(goal, folder / f"relay_{k}_auto.task")
                    break
                except GoalError:
                    continue
            else:
                rows.append({"goal": k, "skipped": True})
                bar.advance(note=f"goal {k}: none planned in {DRAWS} draws")
                continue
            row = {"goal": k, "skipped": False, "chosen": _way(auto), "ways": {}}
            for way in ("auto", *WAYS):
                script = folder / f"relay_{k}_{way}.task"
                try:
                    r = auto if way == "auto" else plan_task(goal, script, relay=way)
                except GoalError as exc:
                    row["ways"][way] = {"error": str(exc).split(": ", 1)[-1]}
                    continue
                script.write_text(r.text)
                row["ways"][way] = {**_run(script, r, args.searches), "predicted_s": r.predicted_s}
            rows.append(row)
            bar.advance(note=f"goal {k}: {row['chosen']}")
    return _summary(rows), {}


def _summary(rows: list[dict]) -> dict:
    done = [r for r in rows if not r["skipped"]]
    print(f"relay benchmark: {len(done)} random goals, one cube across (seeded), each way planned and executed in the kinematic simulator")
    print(f"  {'goal':>4s} | " + " | ".join(f"{w:>17s}" for w in WAYS) + " | model's choice  ran   confirmed")
    confirmed = 0
    for r in rows:
        if r["skipped"]:
            print(f"  {r['goal']:4d} | no goal drawn that plans")
            continue
        cells = []
        for w in WAYS:
            x = r["ways"].get(w, {})
            if "error" in x:
                cells.append(f"{'infeasible':>17s}")
            elif not x.get("success"):
                cells.append(f"{'failed':>17s}")
            else:
                cells.append(f"{x['motion_s']:6.1f} s (pr {x['predicted_s']:4.1f})")
        auto = r["ways"]["auto"]
        ran = [x["motion_s"] for w, x in r["ways"].items() if w != "auto" and x.get("success")]
        ok = bool(auto.get("success")) and bool(ran) and auto["motion_s"] <= min(ran) + 1e-9
        confirmed += ok
        print(f"  {r['goal']:4d} | " + " | ".join(cells) + f" | {r['chosen']:14s} {auto.get('motion_s', float('nan')):5.1f} s  {'yes' if ok else 'NO'}")
    print(f"  the model's choice ran no longer than every other way on {confirmed} of {len(done)} goals (the issue asks >= 4 of 5)")
    return {"goals": len(done), "confirmed": confirmed}

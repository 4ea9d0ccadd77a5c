"""Physics benchmark (issue 21): every task run in MuJoCo, and the DLR logo without compensation.

Per task one seeded run with ``--sim physics`` (the robot sags under gravity, compensated;
hands hold by friction; the world of every step is measured): success, how many placements
land within 5 mm and 3 deg of their targets, the largest placement and TCP errors, the
largest slip, drops, unintended contacts, pushes, and how fast physics ran. Then the DLR logo
without compensation -- the sag it causes and what that costs -- and the thesis' real-robot
finding (6.3.3, 6.4): in a parallel step each arm is planned without knowing how far the
torso sags under the other arm's motion. Per arm and two-arm motion the model's
uncompensated sag is split into the arm's own and what the other arm adds through the torso;
compensation evaluated on the merged two-arm trajectory at execution removes both (the TCP
error with compensation beside it).
"""

from __future__ import annotations

import math
import statistics

from executor.argtypes import PROJECT
from executor.bench.tasks import _task_names
from executor.load import load_task
from executor.physics import PhysicsSimulator, physics_task
from executor.progress import Progress
from executor.report import PLACE_TOLERANCE
from executor.runner import Runner
from executor.settings import RunSettings
from planners.approach import APPROACH_M

HELP = "every task in MuJoCo: placements, TCP errors, slips, drops, contacts; the DLR logo without compensation"
THESIS = {"sag_arms_forward_mm": 30.0}


def add_arguments(p) -> None:
    p.add_argument("--tasks", default="", help="comma-separated task names under tasks/ [default: every task]")


def run(args):
    tasks = [t.strip() for t in args.tasks.split(",") if t.strip()] or _task_names()
    seed = args.seed or 1
    # the DLR logo again without compensation, and with the ideal-grasp ablation (welded)
    runs = [(t, True, "friction") for t in tasks] + ([("dlr_logo", False, "friction"), ("dlr_logo", True, "weld")] if "dlr_logo" in tasks else [])
    rows = []
    with Progress(len(runs), "physics benchmark") as bar:
        for name, compensate, grasp in runs:
            rows.append(_run(name, compensate, seed, grasp))
            bar.advance(note=f"{name}{'' if compensate else ' uncompensated'}{' welded' if grasp == 'weld' else ''}")
    figures: dict[str, float] = {}
    print(f"physics benchmark (MuJoCo), seed {seed}: one run per task, compensated and held by friction unless marked")
    head = f"  {'task':22s} {'ok':>3s} {'steps':>7s} {'placed':>8s} {'place mm':>8s} {'place deg':>9s} {'TCP mm':>7s} {'slip mm':>7s} {'drops':>5s} {'contacts':>8s} {'pushes':>6s} {'x real':>6s}"
    print(head)
    for r in rows:
        label = r["task"] + ("" if r["compensate"] else " (no comp.)") + (" (welded)" if r["grasp"] == "weld" else "")
        print(f"  {label:22s} {'yes' if r['success'] else 'NO':>3s} {r['steps_ok']:>3d}/{r['steps']:<3d} {r['placed_ok']:>3d}/{r['placed']:<4d} "
              f"{r['place_mm']:8.1f} {r['place_deg']:9.1f} {r['tcp_mm']:7.1f} {r['slip_mm']:7.1f} {r['drops']:5d} {r['contacts']:8d} "
              f"{r['pushes']:6d} {r['realtime']:6.1f}")  # fmt: skip
        key = r["task"].replace("/", "_") + ("" if r["compensate"] else "_uncompensated") + ("_welded" if r["grasp"] == "weld" else "")
        figures.update({f"{key}.{k}": v for k, v in r.items() if isinstance(v, (int, float)) and not isinstance(v, bool)})
        figures[f"{key}.success"] = int(r["success"])
        if not r["success"] and r["failure"]:
            print(f"      failed at step {r['failure']}")
    split = [r for r in rows if r["task"] == "dlr_logo" and r["grasp"] == "friction"]
    if len(split) == 2:
        _split_table(split[0], split[1], figures)
    return figures, THESIS


def _run(name: str, compensate: bool, seed: int, grasp: str = "friction") -> dict:
    task = physics_task(load_task(PROJECT / "tasks" / f"{name}.task"))
    sim = PhysicsSimulator(task.spec, task.scene, math.radians(1.0), compensate=compensate, grasp=grasp)
    report = Runner(task, RunSettings(seed=seed, approach_m=APPROACH_M), simulator=sim).run()
    return {"task": name, "compensate": compensate, "grasp": grasp, **summary(report, len(task.graph.steps))}


def summary(report, steps: int) -> dict:
    """A physics run's figures: steps and placements within tolerance, the largest placement,
    TCP and slip errors, drops, unintended contacts, pushes, speed, the first failure."""
    phys = report.physics or {"placements": {}, "realtime_factor": 0.0}
    measured = [s for s in report.steps if s.physics]
    placed = phys["placements"]
    failed = next((s for s in report.steps if s.status != "ok"), None)
    return {
        "success": report.success,
        "steps": steps,
        "steps_ok": sum(s.status == "ok" for s in report.steps),
        "placed": len(placed),
        "placed_ok": sum(e["error_mm"] <= PLACE_TOLERANCE[0] and e["error_deg"] <= PLACE_TOLERANCE[1] for e in placed.values()),
        "place_mm": max((e["error_mm"] for e in placed.values()), default=0.0),
        "place_deg": max((e["error_deg"] for e in placed.values()), default=0.0),
        "tcp_mm": max((e["max_mm"] for s in measured for e in s.physics["tcp_error"].values()), default=0.0),
        "slip_mm": max((v for s in measured for v in s.physics["slip_mm"].values()), default=0.0),
        "drops": sum("dropped" in s.message for s in report.steps),
        "contacts": sum(len(s.physics["contacts"]) for s in measured),
        "pushes": sum(len(s.physics["pushed"]) for s in measured),
        "realtime": float(phys.get("realtime_factor") or 0.0),
        "failure": f"{failed.index} (line {failed.line}): {failed.message[:160]}" if failed else "",
        "split": [(s.index, s.strategy, s.physics.get("sag_split", {}), s.physics["tcp_error"]) for s in measured],
    }


def _split_table(compensated: dict, plain: dict, figures: dict) -> None:
    """Per parallel step of the DLR logo: each arm's own sag and the other arm's share, and
    the TCP errors measured without and with compensation."""
    measured = {i: tcp for i, _, _, tcp in compensated["split"]}
    own, other, ratio, plain_tcp, comp_tcp = [], [], [], [], []
    for index, strategy, split, tcp in plain["split"]:
        if strategy != "parallel" or not split:
            continue
        for side, e in split.items():
            own.append(e["own_mm"])
            other.append(e["other_mm"])
            ratio.append(e["other_mm"] / max(e["total_mm"], 1e-9))
            plain_tcp.append(tcp.get(side, {}).get("max_mm", 0.0))
            if index in measured and side in measured[index]:
                comp_tcp.append(measured[index][side]["max_mm"])
    if not own:
        return
    figures.update({"parallel_own_sag_median_mm": statistics.median(own), "parallel_other_arm_sag_median_mm": statistics.median(other),
                    "parallel_other_arm_sag_max_mm": max(other), "parallel_tcp_error_uncompensated_median_mm": statistics.median(plain_tcp),
                    "parallel_tcp_error_compensated_median_mm": statistics.median(comp_tcp) if comp_tcp else float("nan")})  # fmt: skip
    print(f"  thesis 6.3.3/6.4 -- parallel steps of the DLR logo ({len(own)} arm-motions): the model's uncompensated TCP sag per arm is "
          f"its own {statistics.median(own):.1f} mm (median; max {max(own):.1f}) plus {statistics.median(other):.1f} mm (median; max "
          f"{max(other):.1f}, {100 * statistics.median(ratio):.0f} % of the total) that the other arm's motion adds through the torso, "
          f"which a planner of one arm cannot know")  # fmt: skip
    print(f"    measured TCP error in those motions: {statistics.median(plain_tcp):.1f} mm median uncompensated, "
          f"{figures['parallel_tcp_error_compensated_median_mm']:.1f} mm with compensation evaluated on the merged two-arm trajectory "
          f"at execution (what is left is tracking lag in motion)")  # fmt: skip

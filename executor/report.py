"""Run reports: one record per step, totals per strategy; JSON and a table."""

from __future__ import annotations

import copy
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from robots.textio import write_atomic

STRATEGIES = ("parallel", "joint", "sequential")


def where(file: str, line: int, task: str) -> str:
    """A step's line, with its file's name when it comes from an included script."""
    return str(line) if not file or Path(file).resolve() == Path(task).resolve() else f"{Path(file).name}:{line}"


def clip(text: str, width: int) -> str:
    """At most ``width`` characters, an ellipsis where cut (a cut name never reads as another)."""
    return text if len(text) <= width else text[: width - 1] + "…"


@dataclass
class StepReport:
    index: int
    line: int
    op: str
    arms: list[str]
    strategy: str
    reason: str
    planning_s: float = 0.0  # wall-clock of the planning phase (both arms at once when parallel)
    execution_s: float = 0.0  # motion time in the simulator
    path_length_rad: float = 0.0
    status: str = "pending"  # ok | failed | cancelled
    collisions: list[dict] = field(default_factory=list)
    planning_s_by_arm: dict[str, float] = field(default_factory=dict)
    planner_overlap_s: float = 0.0  # how long the two worker processes planned at the same time
    escalated_from: str | None = None
    message: str = ""
    collision_checks: int = 0
    worker_restarts: int = 0
    plan_ahead_saved_s: float = 0.0  # wall-clock: planned while the step before executed
    file: str = ""  # the script the step comes from (an included file names itself)
    t_start_s: float = 0.0  # simulated clock when the step's motion began [s]
    t_end_s: float = 0.0  # ... and when it ended
    corners: int = 0  # interior corners of the step's planned paths
    corner_stops: int = 0  # ... where the arm stops (all of them with --timing segments)
    max_deviation_rad: float = 0.0  # largest distance of a blended corner from its path
    #: both hands on one object (issue 12): the closed chain's largest relative-pose error over
    #: every executed sample (the simulator's measurement) [mm, deg]; None: no such motion
    chain_error_mm: float | None = None
    chain_error_deg: float | None = None
    transfer_t_s: float | None = None  # a hand-over: the simulated moment the object changes hands
    holds: dict[str, str] = field(default_factory=dict)  # after the step: side -> what that hand holds
    #: --sim physics: what MuJoCo measured in the step (executor/physics.py merge_physics); None: kinematic
    physics: dict | None = None

    def add_paths(self, *results) -> None:
        """Count the corners of the planned paths this step executes (planners' PlanResults)."""
        for r in results:
            self.corners += r.corners
            self.corner_stops += r.corner_stops
            self.max_deviation_rad = max(self.max_deviation_rad, r.max_deviation_rad)


@dataclass
class RunReport:
    task: str
    seed: int
    strategy_override: str
    planner: str
    steps: list[StepReport] = field(default_factory=list)
    success: bool = False
    wall_s: float = 0.0
    interrupted: bool = False
    cancelled: bool = False
    notes: list[str] = field(default_factory=list)
    timing: str = "continuous"  # continuous | segments (RunSettings.timing)
    plan_ahead_saving_s: float = 0.0  # projected for a real robot: sum min(plan k+1, motion k)
    plan_ahead_saved_s: float = 0.0  # measured here: planning overlapped with simulation
    physics: dict | None = None  # --sim physics: placements' final errors, physical and wall time

    def two_hands(self) -> list[str]:
        """Lines on hand-overs and closed-chain motions (empty when the run had none)."""
        out = [
            f"hand-over, line {s.line}: {s.op}; the object changed hands at t = {s.transfer_t_s:.2f} s"
            for s in self.steps
            if s.transfer_t_s is not None
        ]
        chain = [s for s in self.steps if s.chain_error_mm is not None]
        if chain:
            mm = max(s.chain_error_mm or 0.0 for s in chain)
            deg = max(s.chain_error_deg or 0.0 for s in chain)
            out.append(
                f"closed chain (both hands on one object) in {len(chain)} step{'s' if len(chain) != 1 else ''}: the hands' relative pose "
                f"was off by at most {mm:.2g} mm and {deg:.2g} deg at any executed sample (limit 1 mm, 0.5 deg)"
            )
        return out

    def totals(self) -> dict:
        by = {s: {"steps": 0, "planning_s": 0.0, "execution_s": 0.0} for s in STRATEGIES}
        for s in self.steps:
            if s.strategy in by:
                by[s.strategy]["steps"] += 1
                by[s.strategy]["planning_s"] += s.planning_s
                by[s.strategy]["execution_s"] += s.execution_s
        return {
            "planning_s": sum(s.planning_s for s in self.steps),
            "execution_s": sum(s.execution_s for s in self.steps),
            "wall_s": self.wall_s,
            "steps": len(self.steps),
            "failed": sum(s.status != "ok" for s in self.steps),
            "worker_restarts": max((s.worker_restarts for s in self.steps), default=0),
            "collisions": sum(len(s.collisions) for s in self.steps),
            "by_strategy": by,
            "plan_ahead_saving_s": self.plan_ahead_saving_s,
            "plan_ahead_saved_s": self.plan_ahead_saved_s,
        }

    def to_json(self) -> dict:
        return {
            "task": self.task,
            "seed": self.seed,
            "strategy_override": self.strategy_override,
            "planner": self.planner,
            "timing": self.timing,
            "success": self.success,
            "interrupted": self.interrupted,
            "cancelled": self.cancelled,
            "steps": [asdict(s) for s in self.steps],
            "totals": self.totals(),
            "notes": self.notes,
            "physics": self.physics,
        }

    def write(self, path: str | Path) -> None:
        write_atomic(path, json.dumps(self.to_json(), indent=2) + "\n")

    def table(self) -> str:
        out = [
            f"{'step':>4s} {'line':>4s}  {'operation':40s} {'strategy':10s} {'plan L/R [s]':>13s} {'plan [s]':>8s} {'exec [s]':>8s}  status  reason"
        ]
        for s in self.steps:
            if "both" in s.planning_s_by_arm:
                lr = f"14-DOF {s.planning_s_by_arm['both']:.2f}"
            elif s.planning_s_by_arm:
                lr = "/".join(f"{s.planning_s_by_arm.get(a, 0.0):.2f}" for a in ("left", "right"))
            else:
                lr = "-"
            strat = s.strategy + ("*" if s.escalated_from else "")
            line = where(s.file, s.line, self.task)
            out.append(
                f"{s.index:4d} {line:>4s}  {clip(s.op, 40):40s} {strat:10s} {lr:>13s} {s.planning_s:8.3f} {s.execution_s:8.2f}  {s.status:6s}  {clip(s.reason, 90)}"
            )
            if s.status != "ok" and s.message:
                out.append(f"{'':11s}{s.message}")
        t = self.totals()
        out.append("")
        out.append(
            f"totals: {t['steps']} steps, {t['failed']} failed, {t['collisions']} collisions; planning {t['planning_s']:.2f} s, motion {t['execution_s']:.2f} s, wall {t['wall_s']:.1f} s"
        )
        for name, v in t["by_strategy"].items():
            if v["steps"]:
                out.append(f"  {name:10s} {v['steps']:3d} steps  planning {v['planning_s']:7.2f} s  motion {v['execution_s']:7.2f} s")
        if any(s.escalated_from for s in self.steps):
            out.append("  * escalated: the first strategy failed, see the report's escalated_from and message")
        return "\n".join(out)


PLACE_TOLERANCE = (5.0, 3.0)  # a placement within 5 mm and 3 deg of its target counts as placed (issue 21)


def physics_lines(report: RunReport) -> list[str]:
    """--sim physics: per step what MuJoCo measured, each placed object's final error, the totals."""
    phys = report.physics
    if phys is None:
        return []
    out = [f"physics ({'compensated' if phys['compensate'] else 'not compensated'}"
           f"{', ideal grasps: objects welded to the hand (an ablation)' if phys.get('grasp') == 'weld' else ''}): per step the largest TCP error planned vs measured, slip, unintended contacts, pushes",
           f"{'step':>4s}  {'TCP L [mm]':>10s} {'TCP R [mm]':>10s} {'slip [mm]':>9s} {'contacts':>8s} {'pushed':>6s}"]  # fmt: skip
    contacts = drops = 0
    for st in report.steps:
        p = st.physics
        if p is None:
            continue
        tcp = {s: p["tcp_error"].get(s, {}).get("max_mm") for s in ("left", "right")}
        slip = max(p["slip_mm"].values(), default=0.0)
        contacts += len(p["contacts"])
        drops += "dropped" in st.message
        out.append(
            f"{st.index:4d}  {_mm(tcp['left']):>10s} {_mm(tcp['right']):>10s} {slip:9.1f} {len(p['contacts']):8d} {len(p['pushed']):6d}"
            + "".join(f"\n      contact at t = {c['t_s']:.2f} s: {c['link']} <-> {c['other']}" for c in p["contacts"])
            + "".join(f"\n      pushed: {q['object']} by {', '.join(q['by']) or 'something'}, {q['moved_mm']:.0f} mm, {q['turned_deg']:.0f} deg" for q in p["pushed"])
        )
    placed = phys["placements"]
    ok = [n for n, e in placed.items() if e["error_mm"] <= PLACE_TOLERANCE[0] and e["error_deg"] <= PLACE_TOLERANCE[1]]
    if placed:
        out.append("placements (final error against the target: position of the centre, rotation modulo the object's symmetries and the 15 deg turns a place may choose):")
        for n, e in sorted(placed.items(), key=lambda kv: -kv[1]["error_mm"]):
            flag = "" if n in ok else "  <- beyond 5 mm / 3 deg"
            out.append(f"  {n:12s} {e['error_mm']:6.2f} mm {e['error_deg']:6.2f} deg{flag}")
        worst_mm = max(e["error_mm"] for e in placed.values())
        worst_deg = max(e["error_deg"] for e in placed.values())
        out.append(f"placed: {len(ok)} of {len(placed)} within 5 mm and 3 deg (largest {worst_mm:.1f} mm, {worst_deg:.1f} deg)")
    rt = phys.get("realtime_factor")
    out.append(f"physics: {drops} drops, {contacts} unintended contacts; {phys['physical_s']:.1f} s simulated in {phys['wall_s']:.1f} s of wall time"
               + (f" ({rt:.1f}x real time)" if rt else ""))  # fmt: skip
    return out


def _mm(v) -> str:
    return "-" if v is None else f"{v:.1f}"


def merge_physics(acc: dict | None, new: dict | None) -> dict | None:
    """A step's physics from its motions' and hand actions': the worst TCP error per arm, the
    largest slip per object, every contact and push, the physical time."""
    if new is None:
        return acc
    if acc is None:
        return copy.deepcopy(new)
    for side, e in new["tcp_error"].items():
        old = acc["tcp_error"].get(side, {"max_mm": 0.0, "rms_mm": 0.0})
        acc["tcp_error"][side] = {"max_mm": max(old["max_mm"], e["max_mm"]), "rms_mm": max(old["rms_mm"], e["rms_mm"])}
    for name, mm in new["slip_mm"].items():
        acc["slip_mm"][name] = max(acc["slip_mm"].get(name, 0.0), mm)
    seen = {(c["link"], c["other"]) for c in acc["contacts"]}
    acc["contacts"] += [c for c in new["contacts"] if (c["link"], c["other"]) not in seen]
    acc["pushed"] += new["pushed"]
    acc["marks"] = acc.get("marks", []) + new.get("marks", [])
    acc["physical_s"] = round(acc["physical_s"] + new["physical_s"], 3)
    for side, e in new.get("sag_split", {}).items():
        old = acc.setdefault("sag_split", {}).get(side, {})
        acc["sag_split"][side] = {k: max(v, old.get(k, 0.0)) for k, v in e.items()}
    return acc

"""Run reports: one record per step, totals per strategy, JSON (the text ``bimanual run`` prints: executor/report_text.py)."""

from __future__ import annotations

import copy
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from robots.textio import write_atomic

STRATEGIES = ("parallel", "joint", "sequential")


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
    physics: dict | None = None  # --sim physics: placements' final errors, physical and wall time

    @property
    def plan_ahead_saving_s(self) -> float:
        """Projected for a real robot (thesis 7.1): planning step k+1 while step k executes saves min(plan k+1, motion k)."""
        s = self.steps
        return float(sum(min(s[k + 1].planning_s, s[k].execution_s) for k in range(len(s) - 1)))

    @property
    def plan_ahead_saved_s(self) -> float:
        """Measured here: planning that ran while the simulator executed the step before."""
        return float(sum(st.plan_ahead_saved_s for st in self.steps))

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


PLACE_TOLERANCE = (5.0, 3.0)  # a placement within 5 mm and 3 deg of its target counts as placed (issue 21)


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

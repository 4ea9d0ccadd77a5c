"""Planning runs in OMPL's benchmark log format (issue 22.4).

``ompl_benchmark_statistics`` (installed with the ompl wheel) reads these logs into the
SQLite database that Planner Arena shows. One log per case: the experiment (case, seed,
time limit, machine), one planner, and one line per run with the properties Planner Arena
plots -- time, solved, status, path length, waypoints, smoothing time and the collision
checks. The status enum is OMPL's ``PlannerStatus`` in its own order.
"""

from __future__ import annotations

import datetime
import math
import platform
import socket
from pathlib import Path

from robots.textio import write_atomic

#: ompl::base::PlannerStatus, in the order of its enum (the log names each value by its index)
STATUS = ("Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout", "Approximate solution",
          "Exact solution", "Crash", "Abort", "Infeasible")  # fmt: skip
#: our PlanResult statuses -> PlannerStatus
_STATUS_OF = {"solved": "Exact solution", "timeout": "Timeout", "start in collision": "Invalid start", "goal in collision": "Invalid goal",
              "no IK": "Invalid goal", "set-up failed": "Invalid goal", "failed": "Abort"}  # fmt: skip
#: per run: (property, OMPL type, how it is read from a run record)
PROPERTIES = (
    ("time", "REAL", lambda r: r["time_s"]),
    ("solved", "BOOLEAN", lambda r: int(r["solved"])),
    ("status", "ENUM", lambda r: STATUS.index(_STATUS_OF.get(r["status"], "Unknown status"))),
    ("solution length", "REAL", lambda r: r.get("path_length_rad")),
    ("solution segments", "INTEGER", lambda r: r["waypoints"] - 1 if r.get("waypoints") else None),
    ("simplification time", "REAL", lambda r: r.get("smooth_s")),
    ("raw waypoints", "INTEGER", lambda r: r.get("raw_waypoints")),
    ("trajectory duration", "REAL", lambda r: r.get("duration_s")),
    ("collision checks", "INTEGER", lambda r: r["checks"]),
)


def _value(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "nan"
    return f"{v:.9g}" if isinstance(v, float) else str(int(v))


def write_log(folder: str | Path, name: str, records: list[dict], *, planner: str, seed: int, deadline_s: float, total_s: float,
              setup: str) -> Path:  # fmt: skip
    """``folder/name.log``: the runs of one case with one planner."""
    import ompl

    out = Path(folder) / f"{name}.log"
    lines = [
        f"OMPL version {getattr(ompl, '__version__', '0.0.0')}",
        f"Experiment {name}",
        f"Running on {socket.gethostname() or 'localhost'}",
        f"Starting at {datetime.datetime.now().strftime('%Y-%b-%d %H:%M:%S')}",
        "<<<|",
        setup,
        "|>>>",
        "<<<|",
        f"{platform.processor() or platform.machine()}; bimanual's planning benchmark",
        "|>>>",
        f"{seed} is the random seed",
        f"{deadline_s:g} seconds per run",
        "0 MB per run",
        f"{len(records)} runs per planner",
        f"{total_s:.6g} seconds spent to collect the data",
        "1 enum type",
        "status|" + "|".join(STATUS),
        "1 planners",
        f"geometric_{planner}",
        "0 common properties",
        f"{len(PROPERTIES)} properties for each run",
        *(f"{prop} {kind}" for prop, kind, _ in PROPERTIES),
        f"{len(records)} runs",
        *("".join(f"{_value(get(r))}; " for _, _, get in PROPERTIES) for r in records),
        ".",
    ]
    Path(folder).mkdir(parents=True, exist_ok=True)
    write_atomic(out, "\n".join(lines) + "\n")
    return out

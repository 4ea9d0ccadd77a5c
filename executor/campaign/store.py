"""A campaign's SQLite file: one row per run, keyed by the run's hash, written as each run
finishes (WAL: a reader -- ``campaign report`` -- may look while a campaign writes).

The artefact of a row (the run's full report, JSON) lies beside the file, in
``RESULTS.runs/<key>.json``, written before its row: a row always has its artefact.
"""

from __future__ import annotations

import datetime
import json
import math
import sqlite3
from pathlib import Path

from executor.errors import UsageError
from robots.textio import write_atomic

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,          -- hash of params, inputs, code and library versions
    campaign TEXT NOT NULL,
    kind TEXT NOT NULL,            -- task | case
    target TEXT NOT NULL,          -- task script path or case name
    seed INTEGER NOT NULL,
    params TEXT NOT NULL,          -- JSON: every run option
    code_version TEXT NOT NULL,    -- git commit (+ a hash of uncommitted changes) and library versions
    status TEXT NOT NULL,          -- ok | failed | invalid | time limit | error
    success INTEGER NOT NULL,
    planning_s REAL, smoothing_s REAL, motion_s REAL, wall_s REAL,
    figures TEXT NOT NULL,         -- JSON: every figure of the run's report
    steps TEXT,                    -- JSON: per step: strategy, status, planning, motion, path length
    paths_digest TEXT,             -- hash of every executed trajectory (same seed, same paths)
    message TEXT,
    artefact TEXT,                 -- the run's report (JSON), relative to the database's folder
    attempts INTEGER NOT NULL,     -- how often a worker started it (a worker that died: retried)
    host TEXT, pid INTEGER,
    finished_at TEXT NOT NULL
);
"""
COLUMNS = ("key", "campaign", "kind", "target", "seed", "params", "code_version", "status", "success", "planning_s", "smoothing_s",
           "motion_s", "wall_s", "figures", "steps", "paths_digest", "message", "artefact", "attempts", "host", "pid", "finished_at")  # fmt: skip


class Store:
    def __init__(self, path: str | Path, *, create: bool = True) -> None:
        self.path = Path(path)
        if not create and not self.path.is_file():
            raise UsageError(f"{path}: no such results database")
        if self.path.is_dir():
            raise UsageError(f"--db {path}: is a folder; give a file name")
        if create and not self.path.parent.is_dir():
            raise UsageError(f"--db {path}: the folder {self.path.parent} does not exist")
        try:
            self.db = sqlite3.connect(self.path, timeout=30.0)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.executescript(SCHEMA)
        except sqlite3.DatabaseError as exc:
            raise UsageError(f"{path}: not a results database ({exc})") from None
        self.artefacts = self.path.with_name(self.path.name + ".runs")

    def keys(self) -> set[str]:
        return {k for (k,) in self.db.execute("SELECT key FROM runs")}

    def add(self, run, code_version: str, campaign: str, result: dict, attempts: int) -> None:
        """The run's artefact, then its row (INSERT OR IGNORE: a run is counted once)."""
        artefact = None
        report = result.get("report")
        if report is not None:
            self.artefacts.mkdir(exist_ok=True)
            write_atomic(self.artefacts / f"{run.key}.json", json.dumps(report) + "\n")
            artefact = f"{self.artefacts.name}/{run.key}.json"
        f = result.get("figures", {})
        row = {
            "key": run.key, "campaign": campaign, "kind": run.kind, "target": run.target, "seed": run.seed,
            "params": json.dumps(dict(run.options), sort_keys=True), "code_version": code_version, "status": result["status"],
            "success": int(bool(result["success"])), "planning_s": _num(f.get("planning_s")), "smoothing_s": _num(f.get("smoothing_s")),
            "motion_s": _num(f.get("motion_s")), "wall_s": _num(result.get("wall_s")), "figures": json.dumps(f, sort_keys=True),
            "steps": json.dumps(result.get("steps", [])), "paths_digest": result.get("paths_digest"), "message": result.get("message", ""),
            "artefact": artefact, "attempts": attempts, "host": result.get("host"), "pid": result.get("pid"),
            "finished_at": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        }  # fmt: skip
        with self.db:
            self.db.execute(f"INSERT OR IGNORE INTO runs ({','.join(COLUMNS)}) VALUES ({','.join('?' * len(COLUMNS))})",
                            [row[c] for c in COLUMNS])  # fmt: skip

    def rows(self) -> list[dict]:
        cur = self.db.execute(f"SELECT {','.join(COLUMNS)} FROM runs ORDER BY campaign, kind, target, seed, params")
        out = []
        for values in cur:
            row = dict(zip(COLUMNS, values, strict=True))
            row["params"], row["figures"] = json.loads(row["params"]), json.loads(row["figures"])
            row["steps"] = json.loads(row["steps"] or "[]")
            out.append(row)
        return out

    def close(self) -> None:
        self.db.close()


def _num(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None

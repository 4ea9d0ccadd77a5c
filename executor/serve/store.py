"""The served robot's run history on disk (issue 20.14): memory stays flat, a restart loses nothing.

One folder per run under ``STATE/runs/ID/``:

* ``record.json`` -- what was submitted (script, path, seed, strategy, reset), its state,
  step k of n and when it was made; rewritten (atomically) at every change of state;
* ``events.json`` -- every event the run sent, once it has ended;
* ``report.json`` -- its report, once it has ended;
* ``trajectory.json`` -- its trajectory in the viewer's format, once it has ended (if it moved);

and ``STATE/world.json``, the world the last run left (scene, joint values, objects, hands).
While a run executes, its events and frames live in memory (the live view streams them);
when it ends they go to disk and leave memory, so a server's memory does not grow with the
runs it has done. Every file is written to a temporary name and renamed: a crash never
leaves half a file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` to ``path`` atomically (a temporary file in the same folder, then a rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_json(path: Path, default: Any = None) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return default


class RunStore:
    """The run history under one state folder."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self.runs = directory / "runs"
        self.runs.mkdir(parents=True, exist_ok=True)

    def folder(self, run_id: str) -> Path:
        return self.runs / run_id

    def save_record(self, run_id: str, record: dict) -> None:
        write_json(self.folder(run_id) / "record.json", record)

    def save_end(self, run_id: str, events: list[dict], report: dict | None, trajectory: dict | None) -> None:
        """What a finished run leaves: its events, report and trajectory (written before its record says it ended)."""
        d = self.folder(run_id)
        write_json(d / "events.json", events)
        if report is not None:
            write_json(d / "report.json", report)
        if trajectory is not None:
            write_json(d / "trajectory.json", trajectory)

    def records(self) -> list[dict]:
        """Every stored run's record, in the order of their ids (r1, r2, ... r10)."""
        out = [r for p in self.runs.glob("*/record.json") if (r := read_json(p)) is not None and "id" in r]
        return sorted(out, key=lambda r: (len(r["id"]), r["id"]))

    def events(self, run_id: str) -> list[dict]:
        return read_json(self.folder(run_id) / "events.json", [])

    def report(self, run_id: str) -> dict | None:
        return read_json(self.folder(run_id) / "report.json")

    def trajectory(self, run_id: str) -> dict | None:
        return read_json(self.folder(run_id) / "trajectory.json")

    def save_world(self, world: dict) -> None:
        write_json(self.directory / "world.json", world)

    def world(self) -> dict | None:
        return read_json(self.directory / "world.json")

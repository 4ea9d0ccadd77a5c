"""The trajectory file (``bimanual run --trajectory FILE``): format, writing, checked reading.

Format ``bimanual-trajectory``, version 1 (JSON, one object)::

    {"format": "bimanual-trajectory", "version": 1,
     "robot": "justin",                 # the profile the joint names belong to
     "task": "tasks/dlr_logo.task", "scene": "/abs/path/scene.yaml", "seed": 1,
     "joint_names": [...],             # the robot's joints, in the order of every "q"
     "frames": [                       # 20 per second of motion, and the end of each motion
        {"t_s": 0.0,                   # simulated time [s], non-decreasing
         "q": [...],                   # every joint [rad | m], couplings applied
         "objects": {"cube_1": [x, y, z, qx, qy, qz, qw], ...},  # bottom centre, world frame
         "held": ["cube_1"], "held_by": {"left": "cube_1"}}, ...],
     "steps": [                        # the run report's steps (executor/report.py), each with
        {"index", "line", "file", "op", "arms", "strategy", "reason", "status", "message",
         "planning_s", "planning_s_by_arm", "execution_s",
         "t_start_s", "t_end_s"}, ...]}   # its motion's interval on the frames' clock

A reader refuses another format or version, a robot it does not know, joint names that
are not that robot's, and frames that are not finite, of the wrong length or out of order.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

from executor.errors import InputError
from robots.textio import TextFileError, read_text

FORMAT = "bimanual-trajectory"
VERSION = 1
MAX_BYTES = 500_000_000  # a trajectory is data we wrote; far larger than any task's


def document(task, report, frames: list[dict], seed: int) -> dict[str, Any]:
    """The trajectory file's content for a run (its report's steps with their intervals)."""
    return make(header(task), seed, frames, [asdict(s) for s in report.steps])


def header(task) -> dict[str, Any]:
    """What a trajectory says of its task: robot, script, scene and joint names."""
    return {"robot": task.spec.name, "task": str(task.path), "scene": str(Path(task.scene.file).resolve()),
            "joint_names": list(task.spec.joint_names)}  # fmt: skip


def make(head: dict[str, Any], seed: int, frames: list[dict], steps: list[dict]) -> dict[str, Any]:
    return {"format": FORMAT, "version": VERSION, **head, "seed": seed, "frames": frames, "steps": steps}


def load(path: str | Path) -> dict[str, Any]:
    """Read and check a trajectory file; InputError (one line) on anything wrong."""
    path = Path(path)
    try:
        doc = json.loads(read_text(path, max_bytes=MAX_BYTES))
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except TextFileError as exc:
        raise InputError(str(exc)) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not a trajectory: broken JSON at line {exc.lineno}, column {exc.colno} ({exc.msg})") from None
    check(doc, str(path))
    return doc


def check(doc: Any, where: str) -> None:
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        found = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise InputError(f"{where}: not a {FORMAT} file (format: {found!r}); write one with: bimanual run TASK --trajectory FILE")
    if doc.get("version") != VERSION:
        raise InputError(f"{where}: {FORMAT} version {doc.get('version')!r} is not supported (this bimanual reads version {VERSION})")
    for key, kind in (("robot", str), ("joint_names", list), ("frames", list), ("steps", list)):
        if not isinstance(doc.get(key), kind):
            raise InputError(f"{where}: '{key}' is missing or not a {kind.__name__}")
    if not doc["frames"]:
        raise InputError(f"{where}: the trajectory has no frames (the run moved nothing)")
    n = len(doc["joint_names"])
    last = -math.inf
    for k, f in enumerate(doc["frames"]):
        if not isinstance(f, dict) or not isinstance(f.get("q"), list) or not _number(f.get("t_s")):
            raise InputError(f"{where}: frame {k} is not {{'t_s': number, 'q': [...], ...}}")
        if len(f["q"]) != n:
            raise InputError(f"{where}: frame {k} has {len(f['q'])} joint values, the robot {doc['robot']!r} has {n} joints")
        if not all(_number(v) for v in f["q"]):
            raise InputError(f"{where}: frame {k} (t = {f['t_s']} s) has a joint value that is not a finite number")
        if f["t_s"] < last:
            raise InputError(f"{where}: frame {k} goes back in time (t = {f['t_s']} s after {last} s)")
        last = f["t_s"]
        for name, pose in (f.get("objects") or {}).items():
            if not isinstance(pose, list) or len(pose) != 7 or not all(_number(v) for v in pose):
                raise InputError(f"{where}: frame {k}: the pose of {name!r} is not 7 finite numbers [x, y, z, qx, qy, qz, qw]")


def check_robot(doc: dict[str, Any], spec, where: str) -> None:
    """The file's joints must be exactly the robot's."""
    if list(doc["joint_names"]) != list(spec.joint_names):
        extra = sorted(set(doc["joint_names"]) - set(spec.joint_names))[:3]
        missing = sorted(set(spec.joint_names) - set(doc["joint_names"]))[:3]
        detail = f"unknown joints {extra}" if extra else f"missing joints {missing}" if missing else "the joints are in another order"
        raise InputError(f"{where}: the trajectory does not match robot {spec.name!r}: {detail}")


def _number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)

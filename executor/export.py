"""Trajectories out, in the shape real controllers take (issue 13.4).

Each executed motion becomes two files in the export directory:

* ``step003_1.yaml``: a ROS ``trajectory_msgs/msg/JointTrajectory`` -- ``header``
  (``stamp`` {sec, nanosec}, ``frame_id``), ``joint_names`` (the URDF's names of the joints
  that motion moves), ``points`` with ``positions``, ``velocities``, ``accelerations``,
  ``effort`` (empty) and ``time_from_start`` {sec, nanosec} -- the field names and layout
  of the message, so that ``ros2 topic pub`` or a controller's action client takes it as is;
* ``step003_1.csv``: ``time_s`` and one column per joint (positions [rad]).

``bimanual run TASK --export DIR`` writes the motions as the simulator ran them: every
control period (100 Hz), with the velocities and accelerations the timing computed.
``bimanual export TRAJECTORY.json -o DIR`` works from a trajectory file (20 frames per
second): one motion per step, velocities and accelerations derived from the positions by
finite differences (central inside, one-sided at the ends, zero where the motion rests).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import yaml

from robots.textio import write_atomic


def _duration(t: float) -> dict[str, int]:
    """builtin_interfaces/Duration of t [s], to the nanosecond."""
    sec, nanosec = divmod(round(t * 1e9), 1_000_000_000)
    return {"sec": int(sec), "nanosec": int(nanosec)}


def joint_trajectory(joint_names, times, positions, velocities, accelerations) -> dict:
    """A trajectory_msgs/JointTrajectory as plain data (times strictly increasing, from 0)."""
    times = np.asarray(times, float)
    keep = np.concatenate([[True], np.diff(times) > 1e-9])  # a zero-length step has nothing to say
    t0 = float(times[0])
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(joint_names),
        "points": [
            {
                "positions": [float(x) for x in p],
                "velocities": [float(x) for x in v],
                "accelerations": [float(x) for x in a],
                "effort": [],
                "time_from_start": _duration(float(t) - t0),
            }
            for t, p, v, a, k in zip(times, positions, velocities, accelerations, keep, strict=True)
            if k
        ],
    }


def write_motion(out_dir: Path, name: str, joint_names, times, positions, velocities, accelerations, note: str = "") -> list[Path]:
    """``name.yaml`` (JointTrajectory) and ``name.csv`` in out_dir; returns both paths."""
    msg = joint_trajectory(joint_names, times, positions, velocities, accelerations)
    head = "# trajectory_msgs/msg/JointTrajectory, written by bimanual" + (f": {note}" if note else "") + "\n"
    yml = out_dir / f"{name}.yaml"
    write_atomic(yml, head + yaml.safe_dump(msg, sort_keys=False, default_flow_style=None, width=4096))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["time_s", *joint_names])
    t0 = float(times[0])
    for t, p in zip(times, positions, strict=True):
        w.writerow([repr(float(t) - t0), *(repr(float(x)) for x in p)])
    path_csv = out_dir / f"{name}.csv"
    write_atomic(path_csv, buf.getvalue())
    return [yml, path_csv]


def finite_differences(times: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Velocities and accelerations at the samples (np.gradient: second order inside), zero at rest ends."""
    t = np.asarray(times, float)
    p = np.asarray(positions, float)
    if len(t) < 3:
        return np.zeros_like(p), np.zeros_like(p)
    v = np.gradient(p, t, axis=0)
    v[0] = v[-1] = 0.0  # every motion starts and ends at rest
    a = np.gradient(v, t, axis=0)
    return v, a


def export_document(doc: dict, out_dir: Path) -> list[Path]:
    """One motion per step of a trajectory file (its frames between the step's start and end)."""
    names = doc["joint_names"]
    t = np.array([f["t_s"] for f in doc["frames"]], float)
    q = np.array([f["q"] for f in doc["frames"]], float)
    written: list[Path] = []
    for step in doc["steps"]:
        lo, hi = step.get("t_start_s", 0.0), step.get("t_end_s", 0.0)
        sel = np.flatnonzero((t >= lo - 1e-9) & (t <= hi + 1e-9))
        if hi - lo <= 1e-9 or len(sel) < 2:
            continue  # hands only, or nothing recorded
        ts, qs = t[sel], q[sel]
        moving = [j for j in range(len(names)) if np.ptp(qs[:, j]) > 1e-12]
        if not moving:
            continue
        ts, idx = np.unique(ts, return_index=True)  # the end frame of a motion may repeat the next's start
        qs = qs[idx][:, moving]
        v, a = finite_differences(ts, qs)
        written += write_motion(out_dir, f"step{step['index']:03d}", [names[j] for j in moving], ts, qs, v, a,
                                note=f"step {step['index']}, line {step.get('line')}: {step.get('op')} (from 20 frames/s; "
                                "velocities and accelerations by finite differences)")  # fmt: skip
    return written

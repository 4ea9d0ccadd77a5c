"""Trajectories out (issue 13.4): ROS JointTrajectory YAML and CSV that a plain reader takes."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from executor.cli import main
from robots.spec import load_robot

ROOT = Path(__file__).resolve().parent.parent


def _check_joint_trajectory(path: Path, spec) -> dict:
    msg = yaml.safe_load(path.read_text(encoding="utf-8"))  # a plain YAML reader
    assert set(msg) == {"header", "joint_names", "points"}
    assert msg["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}
    names = msg["joint_names"]
    assert names and all(n in spec.joint_names for n in names)  # the URDF's names
    idx = [spec.joint_names.index(n) for n in names]
    lo, hi, vmax = spec.lower[idx], spec.upper[idx], spec.velocity[idx]
    times = []
    for p in msg["points"]:
        assert set(p) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
        assert len(p["positions"]) == len(p["velocities"]) == len(p["accelerations"]) == len(names)
        assert p["effort"] == []
        d = p["time_from_start"]
        assert set(d) == {"sec", "nanosec"} and 0 <= d["nanosec"] < 1_000_000_000
        times.append(d["sec"] + d["nanosec"] * 1e-9)
        q = np.array(p["positions"])
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)
        assert np.all(np.abs(p["velocities"]) <= vmax * (1 + 1e-6) + 1e-9)
    assert times[0] == 0.0 and bool(np.all(np.diff(times) > 0))  # strictly increasing
    assert not any(msg["points"][0]["velocities"]) and not any(msg["points"][-1]["velocities"])  # from rest to rest
    return msg


def _check_csv(path: Path, msg: dict) -> None:
    rows = list(csv.reader(path.open(encoding="utf-8")))
    assert rows[0] == ["time_s", *msg["joint_names"]]
    assert len(rows) - 1 == len(msg["points"])
    np.testing.assert_allclose([float(x) for x in rows[-1][1:]], msg["points"][-1]["positions"], atol=1e-12)


@pytest.fixture(scope="module")
def spec():
    return load_robot()


def test_run_exports_every_motion_at_the_control_rate(tmp_path, spec, capsys):
    out = tmp_path / "motions"
    traj = tmp_path / "t.json"
    report = tmp_path / "r.json"
    assert main(["run", str(ROOT / "tasks/crossing.task"), "--seed", "1", "--export", str(out), "--trajectory", str(traj), "--report", str(report)]) == 0
    yamls = sorted(out.glob("*.yaml"))
    # crossing: a parallel step (1 motion), a sequential one (first arm; then its retreat and the
    # second arm: one motion where they run together, else two), a joint one -- and the two hands
    # closing on their cubes
    printed = capsys.readouterr().out
    n = 6 if "sets off while" in json.loads(report.read_text())["steps"][1]["reason"] else 7
    hands = [y for y in yamls if "_hand" in y.name]
    assert len(yamls) == n and len(sorted(out.glob("*.csv"))) == n and len(hands) == 2
    assert f"{n} motions exported" in printed
    for y in yamls:
        msg = _check_joint_trajectory(y, spec)
        _check_csv(y.with_suffix(".csv"), msg)
        t = [p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9 for p in msg["points"]]
        assert np.median(np.diff(t)) == pytest.approx(0.01, abs=1e-9)  # 100 Hz
    # issue 20.15: a hand's fingers take its real time (the URDF's velocity, the profile's
    # acceleration and jerk), and the exported files, fed back in order, end where the run ended
    for y in hands:
        msg = yaml.safe_load(y.read_text())
        assert all(n.startswith(("left_f", "right_f")) for n in msg["joint_names"])
        last = msg["points"][-1]["time_from_start"]
        assert last["sec"] + last["nanosec"] * 1e-9 > 0.2
    q = spec.configuration("crossing_5_5").copy()
    for y in yamls:  # step, then motion order
        msg = yaml.safe_load(y.read_text())
        q[[spec.joint_index(j) for j in msg["joint_names"]]] = msg["points"][-1]["positions"]
    final = json.loads(traj.read_text())["frames"][-1]["q"]
    np.testing.assert_allclose(q, final, atol=1e-6)
    # ... and the same run's trajectory file exports one motion per moving step
    out2 = tmp_path / "from_file"
    assert main(["export", str(traj), "-o", str(out2)]) == 0
    files = sorted(out2.glob("*.yaml"))
    assert len(files) == 3
    for y in files:
        _check_csv(y.with_suffix(".csv"), _check_joint_trajectory(y, spec))


def test_export_refuses_a_file_as_folder_and_a_broken_trajectory(tmp_path, capsys):
    f = tmp_path / "f"
    f.write_text("x")
    assert main(["run", str(ROOT / "tasks/crossing.task"), "--export", str(f)]) == 2
    assert "is a file; give a folder" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    assert main(["export", str(bad), "-o", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert err.count("error:") == 1 and "Traceback" not in err

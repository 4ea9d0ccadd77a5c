"""Signals and pipes as a terminal delivers them (issue 10.2-10.4).

Ctrl-C goes to the whole process group (the planner workers too); SIGTERM likewise.
The run stops, the workers exit without a word, the summary says INTERRUPTED, the
report holds the finished steps, and the exit code is 130 / 143.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "executor.cli"]


def _wait_for(stream, needle: str, timeout_s: float) -> list[str]:
    """Read lines from ``stream`` until one contains ``needle``; the lines read so far."""
    lines: list[str] = []
    done = threading.Event()

    def reader():
        for line in stream:
            lines.append(line)
            if needle in line:
                done.set()
                return

    threading.Thread(target=reader, daemon=True).start()
    assert done.wait(timeout_s), f"{needle!r} not seen within {timeout_s} s: {lines}"
    return lines


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["sigint", "sigterm"])
def test_signal_to_the_process_group_mid_run(tmp_path, sig, code):
    report = tmp_path / "r.json"
    proc = subprocess.Popen(
        [*CLI, "run", str(ROOT / "tasks/dlr_logo.task"), "--report", str(report)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )
    try:
        seen = _wait_for(proc.stderr, "running dlr_logo.task: ", 180)  # the 25 % progress line: steps are done
        os.killpg(proc.pid, sig)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    err = "".join(seen) + err
    assert proc.returncode == code, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "INTERRUPTED" in out and "FAILED" not in out, out
    data = json.loads(report.read_text())
    assert data["interrupted"] is True and data["success"] is False
    assert len(data["steps"]) >= 5  # 25 % of 23 steps were reported before the signal
    assert all(s["status"] == "ok" for s in data["steps"][:5])
    assert not list(tmp_path.glob(".r.json.*"))  # no temporary file left behind


def test_broken_pipe_is_quiet():
    proc = subprocess.run(
        f"{sys.executable} -m executor.cli validate tasks/dlr_logo.task --verbose | head -1",
        shell=True,
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert proc.stdout.startswith("tasks/dlr_logo.task: valid")
    assert proc.stderr == "", proc.stderr


def test_report_is_written_atomically(tmp_path, monkeypatch):
    from executor.report import RunReport
    from robots import textio

    path = tmp_path / "r.json"
    RunReport("t", 1, "auto", "RRTConnect").write(path)
    before = path.read_text()

    def dies(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(textio.os, "fsync", dies)  # killed in the middle of writing
    with pytest.raises(KeyboardInterrupt):
        RunReport("t", 2, "auto", "RRTConnect").write(path)
    assert path.read_text() == before and json.loads(before)["seed"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]

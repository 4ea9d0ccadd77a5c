"""Every example is run: the task script validates and runs, the Python snippet plans."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from executor.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_two_cubes_task(tmp_path, capsys):
    assert main(["validate", str(ROOT / "examples/two_cubes.task")]) == 0
    assert main(["run", str(ROOT / "examples/two_cubes.task"), "--report", str(tmp_path / "r.json")]) == 0
    assert "SUCCESS" in capsys.readouterr().out


def test_plan_one_arm_snippet():
    r = subprocess.run([sys.executable, str(ROOT / "examples/plan_one_arm.py")], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("solved:") and r.stderr == ""

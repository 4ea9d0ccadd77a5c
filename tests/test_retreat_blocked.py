"""A sequential step whose first arm can neither retreat out of the shared band nor go back
where it started: validate refuses it, as the run would fail there (found by bench plan-task's
dense two-colour goals, where validate accepted and the run stopped)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TASK = ROOT / "tests" / "data" / "retreat_blocked" / "task.task"


def test_a_first_arm_without_a_free_retreat_is_refused_by_validate():
    r = subprocess.run([sys.executable, "-m", "executor.cli", "validate", str(TASK)], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 1, r.stdout[-2000:]
    errors = [line for line in (r.stdout + r.stderr).splitlines() if ": error: " in line]
    assert len(errors) == 1, errors
    assert errors[0].startswith(f"{TASK}:22:12: error: grab right red_11: the right arm goes first (sequential), then finds no free retreat")
    assert "back where it started it collides: right_f1_link2 <-> object:blue_11" in errors[0]

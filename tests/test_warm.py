"""make pyc compiles every numba kernel into its cache (planners/warm.py): planning then compiles nothing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# after the warm-up: a one-arm request over obstacles and a 14-DOF transfer, through OMPL and
# through the compiled search, every kernel they call found in the cache (a kernel or argument
# type the warm-up leaves out is compiled on first use: a cache miss)
CHECK = """
import contextlib, io, sys
from numba.core.registry import CPUDispatcher
from executor.cli import main
with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
    for collision in ("fast", "fast+compiled"):
        assert main(["bench", "planning", "--cases", "obstacles_case4,cubes_14dof_transfer", "--runs", "2", "--collision", collision]) == 0
hits, missed = 0, []
for name, mod in list(sys.modules.items()):
    if name.startswith(("robots.", "planners.")):
        for fname, f in vars(mod).items():
            if isinstance(f, CPUDispatcher):
                hits += sum(f.stats.cache_hits.values())
                missed += [f"{name}.{fname}{sig}" for sig in f.stats.cache_misses]
print(hits, missed)
"""


def test_after_the_warm_up_planning_compiles_no_kernel():
    warm = subprocess.run([sys.executable, "-m", "planners.warm"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert warm.returncode == 0, warm.stderr
    assert "numba kernels compiled into their cache" in warm.stdout
    got = subprocess.run([sys.executable, "-c", CHECK], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert got.returncode == 0, got.stderr
    hits, missed = got.stdout.strip().split(" ", 1)
    assert int(hits) >= 5 and missed == "[]", got.stdout


def test_an_unknown_group_is_one_message():
    got = subprocess.run([sys.executable, "-m", "planners.warm", "physics"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert got.returncode != 0 and "unknown group 'physics'; groups: collision, search" in got.stderr and "Traceback" not in got.stderr

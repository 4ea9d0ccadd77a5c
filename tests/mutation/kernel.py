"""``make mutation``'s second run: mutmut over the fast core's edge kernel, with numba's JIT off.

mutmut leaves decorated functions alone, and a mutant of compiled code would need a numba
compilation each; so robots/fast_edge.py compiles its edge kernel (``_set_up``,
``edge_free``, ``polyline_free``) by a call after each definition, and this run mutates those
functions as Python (``NUMBA_DISABLE_JIT=1``: numba's decorators return the function itself),
killed by tests/test_edge_kernel.py, which checks them against coal on edges built to
collide only at their last state, only at their first, only inside, in a still arm, inside one
rigid body. It runs in its own folder (``build/mutation-kernel``, a copy of the tracked
files) with its own mutmut section, then prints the score (tests/mutation/score.py).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
WORK = ROOT / "build" / "mutation-kernel"
SECTION = """[tool.mutmut]
source_paths = ["dsl", "executor", "planners", "robots"]
only_mutate = ["robots/fast_edge.py"]
also_copy = ["tasks", "examples", "tests", "pyproject.toml", "robots"]
pytest_add_cli_args_test_selection = ["tests/test_edge_kernel.py"]
"""


def main() -> int:
    if WORK.exists():
        shutil.rmtree(WORK)
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout.decode().split("\0")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file() and not f.startswith("build/"):
            (WORK / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, WORK / f)
    pyproject = (WORK / "pyproject.toml").read_text(encoding="utf-8")
    pyproject = re.sub(r"\[tool\.mutmut\]\n(?:[^\[\n][^\n]*\n)*", SECTION, pyproject)
    (WORK / "pyproject.toml").write_text(pyproject, encoding="utf-8")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    print(f"mutmut over the edge kernel (robots/fast_edge.py), JIT off, in {WORK.relative_to(ROOT)}", flush=True)
    subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", "2"], cwd=WORK, env=env, check=False)
    return subprocess.run([sys.executable, str(ROOT / "tests" / "mutation" / "score.py"), str(WORK)], env=env, check=False).returncode


if __name__ == "__main__":
    sys.exit(main())

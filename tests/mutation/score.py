"""The mutation score per module from mutmut's results (``make mutation``).

Run in the folder mutmut ran in: ``python tests/mutation/score.py [DIR]``. A mutant counts
as killed when a test failed (or timed out, or the type check caught it); one that no
test reaches ("no tests") counts as surviving -- untested code is not guarded. Prints a
table per module, the survivors by name (``mutmut show NAME`` shows one), and exits 1 when a
module is below ``--target`` (90 %, issue 20.19).
"""

from __future__ import annotations

import argparse
import collections
import subprocess
import sys
from pathlib import Path

KILLED = {"killed", "timeout", "caught by type check"}
NOT_RUN = {"skipped", "not checked"}


def results(folder: Path) -> dict[str, str]:
    """mutant name -> status, as ``mutmut results --all true`` prints them."""
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=folder, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise SystemExit(f"mutmut results failed in {folder}: {out.stderr.strip()[-400:]}")
    status = {}
    for line in out.stdout.splitlines():
        name, sep, what = line.strip().partition(": ")
        if sep and "__mutmut_" in name:
            status[name] = what.strip()
    return status


def module_of(name: str) -> str:
    """``executor.report.xǁRunReportǁtotals__mutmut_3`` -> ``executor/report.py``."""
    dotted = name.split(".x")[0] if ".x" in name else name.rsplit(".", 1)[0]
    return dotted.replace(".", "/") + ".py"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folder", nargs="?", default=".", help="where mutmut ran [default: .]")
    p.add_argument("--target", type=float, default=90.0, help="least share killed per module [%%, default: 90]")
    args = p.parse_args(argv)
    status = results(Path(args.folder))
    if not status:
        print(f"no mutants in {args.folder}: did mutmut run there?", file=sys.stderr)
        return 2
    by = collections.defaultdict(collections.Counter)
    survivors = collections.defaultdict(list)
    for name, what in status.items():
        m = module_of(name)
        by[m]["run" if what not in NOT_RUN else "not run"] += 1
        by[m]["killed"] += what in KILLED
        if what not in KILLED | NOT_RUN:
            survivors[m].append(f"{name} ({what})")
    print(f"{'module':28s} {'killed':>7s} {'of':>5s} {'score':>7s}  not run")
    low = []
    for m in sorted(by):
        c = by[m]
        score = 100.0 * c["killed"] / max(c["run"], 1)
        low += [m] if score < args.target else []
        print(f"{m:28s} {c['killed']:7d} {c['run']:5d} {score:6.1f} %  {c['not run']}")
    for m in sorted(survivors):
        print(f"\nsurviving in {m}:")
        for s in sorted(survivors[m]):
            print(f"  {s}")
    if low:
        print(f"\nbelow {args.target:.0f} %: {', '.join(low)}")
    return 1 if low else 0


if __name__ == "__main__":
    sys.exit(main())

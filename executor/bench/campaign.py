"""Campaign throughput (issue 22): the same campaign serially and with N local Ray workers.

One spec (a task script over consecutive seeds), run twice on a local Ray: with one CPU,
then with N. Printed: runs per minute of each, their ratio against the ideal N, whether
both databases hold identical rows (keys and path digests), and how many cores one run
keeps busy on its own -- a run's two planner workers plan the arms of a parallel step at
the same time, so a run is more than one CPU's work, which bounds what N runs on N cores
can gain.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from executor.argtypes import PROJECT, positive_int

HELP = "campaign throughput: runs/min serially and with N Ray workers, identical rows"
THESIS: dict[str, float] = {}


def add_arguments(p) -> None:
    p.add_argument("--task", default="crossing", help="task under tasks/ [default: crossing]")
    p.add_argument("--runs", type=positive_int, default=40, help="seeds, one run each [default: 40]")
    p.add_argument("--workers", type=positive_int, default=2, help="N [default: 2]")
    p.add_argument("--sim", choices=["kinematic", "physics"], default="kinematic", help="the runs' simulator [default: kinematic]")


def _busy() -> tuple[float, float]:
    """(busy, total) jiffies of the whole machine."""
    with open("/proc/stat") as f:
        v = [float(x) for x in f.readline().split()[1:]]
    return sum(v) - v[3] - v[4], sum(v)


def run(args):
    from executor.campaign.engine import run_campaign
    from executor.campaign.spec import load_spec
    from executor.campaign.store import Store

    task = PROJECT / "tasks" / f"{args.task}.task"
    figures: dict[str, float] = {}
    digests = []
    with tempfile.TemporaryDirectory(prefix="bimanual-campaign-") as tmp:
        spec_path = Path(tmp) / "spec.yaml"
        spec_path.write_text(f"name: throughput\ntasks: [{task}]\nseeds: {{from: {args.seed + 1}, count: {args.runs}}}\nsim: {args.sim}\n")
        spec = load_spec(spec_path)
        for workers in (1, args.workers):
            store = Store(Path(tmp) / f"w{workers}.sqlite")
            b0, t0 = _busy()
            w0 = time.perf_counter()
            got: dict = {}
            run_campaign(spec, store, workers=workers, stats=got)
            wall = time.perf_counter() - w0
            b1, t1 = _busy()
            rows = store.db.execute("SELECT key, paths_digest, wall_s FROM runs ORDER BY key").fetchall()
            store.close()
            busy_wall = sum(r[2] for r in rows)
            figures[f"workers_{workers}.runs_per_min_with_start"] = 60 * len(rows) / wall
            figures[f"workers_{workers}.runs_per_min"] = got["steady_runs_per_min"]
            figures[f"workers_{workers}.cores_busy"] = (b1 - b0) / (t1 - t0) * _cores()
            figures[f"workers_{workers}.run_wall_mean_s"] = busy_wall / max(len(rows), 1)
            digests.append([(k, d) for k, d, _ in rows])
    n = args.workers
    speedup = figures[f"workers_{n}.runs_per_min"] / figures["workers_1.runs_per_min"]
    figures.update(speedup=speedup, speedup_per_worker=speedup / n, identical_rows=float(digests[0] == digests[1]))
    print(f"campaign throughput: {args.runs} runs of tasks/{args.task}.task ({args.sim}), a local Ray with 1 and with {n} CPUs "
          f"(runs/min once every worker has started: a worker's first run pays its imports)")  # fmt: skip
    for w in (1, n):
        print(f"  {w} worker{'s' if w > 1 else ' '}: {figures[f'workers_{w}.runs_per_min']:6.1f} runs/min "
              f"({figures[f'workers_{w}.runs_per_min_with_start']:.1f} counting Ray's start); a run takes "
              f"{figures[f'workers_{w}.run_wall_mean_s']:.2f} s; {figures[f'workers_{w}.cores_busy']:.2f} of {_cores()} cores busy")  # fmt: skip
    print(f"  speed-up {speedup:.2f}x with {n} workers = {speedup / n:.2f} x N (the issue asks >= 0.80 x N); rows identical: "
          f"{'yes' if digests[0] == digests[1] else 'NO'}")  # fmt: skip
    return figures, THESIS


def _cores() -> int:
    import os

    return os.cpu_count() or 1

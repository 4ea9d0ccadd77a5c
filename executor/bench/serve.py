"""Script server benchmark: a real `bimanual serve` subprocess on a free loopback port.

* ``/api/validate`` requests per second for the DLR logo script with ``--clients``
  concurrent clients, beside the command line's rate (`bimanual validate` in a loop);
* ``/api/health`` latency (median, p99, max) polled while the DLR logo runs (target: p99
  under 50 ms);
* event latency: a step's "done" event from the runner to the client's event stream;
* ``--runs`` small runs one after the other (grab both crossing cubes from the scene's
  start): submission -> the first ``planned`` event (median, p95; target: median <= 0.2 s,
  issue 20.13: the run process and its planner workers are kept warm), and the server's
  resident memory at start and after every quarter of them (issue 20.14: the run history
  lives on disk; target: within +50 MB over 200 runs).

``--screenshot`` writes the command page during the DLR logo run (the README's picture).
"""

from __future__ import annotations

import http.client
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from executor.argtypes import positive_float, positive_int
from executor.errors import UsageError

HELP = "the script server: validate throughput, start latency and memory over many runs, health latency during a run, event latency"
ROOT = Path(__file__).resolve().parents[2]


def add_arguments(p) -> None:
    p.add_argument("--clients", type=positive_int, default=8, help="concurrent validate clients [default: 8]")
    p.add_argument("--seconds", type=positive_float, default=10.0, help="how long the validate load lasts [default: 10]")
    p.add_argument("--cli-runs", type=positive_int, default=5, help="`bimanual validate` runs for the command line's rate [default: 5]")
    p.add_argument("--screenshot", metavar="PNG", help="write the command page during the DLR logo run here (needs chromium)")
    p.add_argument("--runs", type=positive_int, default=200, help="small runs for the start latency and memory [default: 200]")


def _percentile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, round(q * (len(xs) - 1)))] if xs else float("nan")


def run(args):
    script = (ROOT / "tasks" / "dlr_logo.task").read_text()
    state_dir = tempfile.mkdtemp(prefix="bimanual-bench-serve-")  # a fresh run history: memory from nothing
    proc = subprocess.Popen([sys.executable, "-m", "executor.cli", "serve", "--port", "0", "--state", state_dir], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)  # fmt: skip
    figures: dict[str, float] = {}
    try:
        line = proc.stdout.readline()
        if not line.startswith("bimanual serve: "):
            raise UsageError(f"the server did not start: {line}{proc.stderr.read()}")
        base = line.split()[2].rstrip("/")
        figures.update(_validate_load(base, script, args))  # 1. validation throughput
        starts, memory = _small_runs(base, proc.pid, args.runs)  # 2. start latency and memory over many small runs
        figures.update(start_to_planned_median_s=statistics.median(starts), start_to_planned_p95_s=_percentile(starts, 0.95),
                       rss_start_mb=memory[0][1], rss_end_mb=memory[-1][1], rss_growth_mb=memory[-1][1] - memory[0][1],
                       small_runs=float(len(starts)))  # fmt: skip
        figures.update(_during_a_run(base, script, args))  # 3. health latency and 4. event latency during a DLR logo run
    finally:
        import os
        import signal

        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(30)
    f = figures
    print(f"script server benchmark ({base}, DLR logo):")
    print(f"  /api/validate, {args.clients} clients      {f['validate_requests_per_s']:7.2f} requests/s   (bimanual validate in a loop: "
          f"{f['cli_validations_per_s']:.2f}/s; ratio {f['validate_ratio_to_cli']:.1f}x, target >= 1)")  # fmt: skip
    print(f"  /api/health during the run    median {f['health_median_ms']:.1f} ms, p99 {f['health_p99_ms']:.1f} ms, max "
          f"{f['health_max_ms']:.1f} ms over {f['health_requests']:.0f} requests (target p99 < 50 ms)")  # fmt: skip
    print(f"  step event latency            median {f['event_latency_median_ms']:.1f} ms, max {f['event_latency_max_ms']:.1f} ms "
          f"({f['event_steps']:.0f} steps)")  # fmt: skip
    print(f"  the run: {'succeeded' if f['run_succeeded'] else 'FAILED'}")
    print(f"  submission -> first planned   median {f['start_to_planned_median_s']:.3f} s, p95 "
          f"{f['start_to_planned_p95_s']:.3f} s over {len(starts)} small runs (target median <= 0.2 s)")  # fmt: skip
    print("  server memory (resident)      " + ", ".join(f"{mb:.0f} MB after {n} runs" if n else f"{mb:.0f} MB at start" for n, mb in memory)
          + f"; growth {f['rss_growth_mb']:+.1f} MB (target within +50 MB over 200 runs)")  # fmt: skip
    if args.screenshot:
        print(f"screenshot written to {args.screenshot}")
    return figures, {}


def _validate_load(base: str, script: str, args) -> dict[str, float]:
    """``--clients`` clients validating the DLR logo for ``--seconds``, beside `bimanual validate` in a loop."""
    import httpx

    counts = [0] * args.clients
    stop = time.perf_counter() + args.seconds

    def client(k: int) -> None:
        with httpx.Client(base_url=base, timeout=60) as c:
            while time.perf_counter() < stop:
                r = c.post("/api/validate", json={"script": script, "path": "dlr_logo.task"})
                if r.status_code == 200 and r.json()["valid"]:
                    counts[k] += 1

    t0 = time.perf_counter()
    threads = [threading.Thread(target=client, args=(k,)) for k in range(args.clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    rps = sum(counts) / (time.perf_counter() - t0)
    cli = []
    for _ in range(args.cli_runs):
        t = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "executor.cli", "validate", "tasks/dlr_logo.task"], cwd=ROOT, capture_output=True, check=False
        )
        cli.append(time.perf_counter() - t)
    cli_rate = 1.0 / statistics.median(cli)
    return {"validate_requests_per_s": rps, "cli_validations_per_s": cli_rate, "validate_ratio_to_cli": rps / cli_rate}


def _during_a_run(base: str, script: str, args) -> dict[str, float]:
    """/api/health polled on one keep-alive connection while the DLR logo runs, and each step's
    "done" event's latency from the runner to an event-stream client; then the screenshot."""
    import httpx

    with httpx.Client(base_url=base, timeout=60) as c:
        c.post("/api/world/reset", json={"scene": "scenes/dlr_logo.yaml"})
        run_id = c.post("/api/runs", json={"script": script, "path": "dlr_logo.task", "reset": True}).json()["id"]
    latencies: list[float] = []
    events: list[float] = []
    finished = threading.Event()

    def stream() -> None:
        with httpx.Client(base_url=base, timeout=None) as c, c.stream("GET", f"/api/runs/{run_id}/events") as s:
            for ln in s.iter_lines():
                if ln.startswith("data: "):
                    ev = json.loads(ln[6:])
                    if ev["kind"] == "done":
                        events.append(time.time() - ev["wall"])
                    if ev["kind"] == "end":
                        break
        finished.set()

    threading.Thread(target=stream, daemon=True).start()
    host, port = base.split("//")[1].split(":")
    probe = http.client.HTTPConnection(host, int(port), timeout=60)
    while not finished.is_set():  # as a monitoring client would poll
        t = time.perf_counter()
        probe.request("GET", "/api/health")
        probe.getresponse().read()
        latencies.append(time.perf_counter() - t)
        time.sleep(0.01)
    probe.close()
    with httpx.Client(base_url=base, timeout=60) as c:
        state = c.get(f"/api/runs/{run_id}").json()["state"]
        if args.screenshot:  # a second run for the picture, after the measurement: the browser takes a core
            second = c.post("/api/runs", json={"script": script, "path": "dlr_logo.task", "reset": True}).json()["id"]
            _screenshot(base, second, args.screenshot)
    nan = float("nan")
    return {"health_median_ms": 1e3 * statistics.median(latencies), "health_p99_ms": 1e3 * _percentile(latencies, 0.99),
            "health_max_ms": 1e3 * max(latencies), "health_requests": float(len(latencies)),
            "event_latency_median_ms": 1e3 * statistics.median(events) if events else nan,
            "event_latency_max_ms": 1e3 * max(events) if events else nan, "event_steps": float(len(events)),
            "run_succeeded": float(state == "succeeded")}  # fmt: skip


SMALL_RUN = 'scene "scenes/crossing.yaml"\nstart crossing_5_5\n\nmove_both:\n    left: grab cube_left\n    right: grab cube_right\n'


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def _small_runs(base: str, pid: int, n: int) -> tuple[list[float], list[tuple[int, float]]]:
    """``n`` small runs one after the other: each one's submission -> first ``planned`` event [s]
    (the server's clock is this machine's), and the server's memory at start and every n/4 runs."""
    import httpx

    from executor.progress import Progress

    starts: list[float] = []
    memory = [(0, _rss_mb(pid))]
    bar = Progress(n, "small runs")
    with httpx.Client(base_url=base, timeout=120) as c:
        c.post("/api/world/reset", json={"scene": "scenes/crossing.yaml"})
        time.sleep(3.0)  # the warm run process and its planner workers start once, as a server's would
        for k in range(1, n + 1):
            t = time.time()
            run_id = c.post("/api/runs", json={"script": SMALL_RUN, "path": "small.task", "reset": True}).json()["id"]
            with c.stream("GET", f"/api/runs/{run_id}/events") as s:
                for ln in s.iter_lines():
                    if ln.startswith("data: "):
                        ev = json.loads(ln[6:])
                        if ev["kind"] == "planned" and len(starts) < k:
                            starts.append(ev["wall"] - t)
                        if ev["kind"] == "end":
                            break
            if k % max(1, n // 4) == 0 or k == n:
                memory.append((k, _rss_mb(pid)))
            bar.advance()
    bar.close()
    return starts, memory


def _screenshot(base: str, run_id: str, path: str) -> None:
    """The command page following the run (``/?follow=ID``), a third of the way in."""
    from playwright.sync_api import sync_playwright

    exe = shutil.which("chromium")
    if exe is None:
        return
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(f"{base}/?follow={run_id}&task=dlr_logo.task")
        page.wait_for_function("window.commandPageReady === true", timeout=60000)
        page.wait_for_function("document.querySelectorAll('#steps tr').length >= 8", timeout=300000)
        page.wait_for_timeout(1500)
        page.screenshot(path=path)
        browser.close()

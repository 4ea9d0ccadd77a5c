"""Replay page benchmark: a task run to its page, then the page in headless Chromium.

Prints the page's size (target < 10 MB for the DLR logo), how long it takes to load
(navigation to "ready", target < 3 s) and how many frames per second it renders while
playing at 1x (target >= 30), medians over ``--runs`` page loads. Chromium renders with
its software WebGL (SwiftShader) here: no GPU is needed, and a GPU only makes it faster.
``--screenshot`` and ``--timeline`` write the pictures the README shows.
"""

from __future__ import annotations

import shutil
import statistics
import tempfile
import time
from pathlib import Path

from executor.argtypes import PROJECT, fraction, positive_float, positive_int
from executor.errors import UsageError
from executor.load import load_task
from executor.progress import Progress
from executor.runner import Runner
from executor.settings import RunSettings
from executor.view import trajectory

HELP = "the replay page: size, load time and frames per second in headless Chromium"
TARGETS = {"size_mb": 10.0, "load_s": 3.0, "fps": 30.0}


def add_arguments(p) -> None:
    p.add_argument("--task", default=str(PROJECT / "tasks/dlr_logo.task"), help="task script [default: the project's tasks/dlr_logo.task]")
    p.add_argument("--runs", type=positive_int, default=3, help="page loads (median) [default: 3]")
    p.add_argument("--play-s", type=positive_float, default=3.0, help="seconds of playing per frame-rate measurement [default: 3]")
    p.add_argument("--chromium", default="chromium", help="Chromium executable [default: chromium on PATH]")
    p.add_argument("--out", metavar="HTML", help="keep the page here")
    p.add_argument("--screenshot", metavar="PNG", help="write a screenshot of the page (at --at of the run) here")
    p.add_argument("--at", type=fraction, default=0.45, help="where in the run the screenshot is taken, 0..1 [default: 0.45]")
    p.add_argument("--timeline", metavar="PNG", help="write the run's timeline PNG here")


def run(args):
    exe = shutil.which(args.chromium)
    if exe is None:
        raise UsageError(f"no Chromium at {args.chromium!r}: install Debian's chromium package (make test does) or pass --chromium PATH")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise UsageError("the playwright package is missing: pip install -e '.[dev]'") from None
    from executor.view.write import write_replay, write_timeline_png

    seed = args.seed or 1
    task = load_task(args.task)
    t0 = time.perf_counter()
    bar = Progress(len(task.graph.steps), f"running {Path(args.task).name}")
    runner = Runner(task, RunSettings(seed=seed, record=True), on_step=lambda rep: bar.advance())
    report = runner.run()
    bar.close()
    doc = trajectory.document(task, report, runner.frames, seed)
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(args.out or Path(tmp) / "replay.html")
        write_replay(doc, args.task, page, report.to_json())
        build_s = time.perf_counter() - t0
        size_mb = page.stat().st_size / 1e6
        if args.timeline:
            write_timeline_png(doc, args.task, args.timeline)
        loads, fps, in_page = _measure(sync_playwright, exe, page, args)
    figures = {
        "page_mb": size_mb,
        "load_s_median": statistics.median(loads),
        "load_in_page_s_median": statistics.median(in_page),
        "fps_median": statistics.median(fps),
        "fps_min": min(fps),
        "frames": float(len(doc["frames"])),
        "run_and_page_build_s": build_s,
        "run_success": float(report.success),
    }
    _print(args, seed, report, doc, figures)
    return figures, {}


def _measure(sync_playwright, exe: str, page: Path, args) -> tuple[list[float], list[float], list[float]]:
    """Load the page ``--runs`` times in headless Chromium: time to ready (ours and the page's
    own clock) and frames per second while it plays; the first load's screenshot."""
    loads, fps, in_page = [], [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
        for k in range(max(1, args.runs)):
            tab = browser.new_page(viewport={"width": 1280, "height": 900})
            errors: list[str] = []
            tab.on("pageerror", lambda e, errors=errors: errors.append(str(e)))
            t = time.perf_counter()
            tab.goto(page.as_uri())
            tab.wait_for_function("window.bimanual && window.bimanual.ready", timeout=60000)
            loads.append(time.perf_counter() - t)
            in_page.append(tab.evaluate("window.bimanual.loadMs") / 1000)
            fps.append(tab.evaluate(f"window.bimanual.fps({args.play_s})"))
            if errors:
                raise RuntimeError(f"the page raised: {errors[0]}")
            if k == 0 and args.screenshot:
                tab.evaluate(f"window.bimanual.setTime(window.bimanual.duration * {args.at})")
                tab.screenshot(path=args.screenshot)
            tab.close()
        browser.close()
    return loads, fps, in_page


def _print(args, seed: int, report, doc: dict, figures: dict) -> None:
    size_mb, fps_min = figures["page_mb"], figures["fps_min"]
    print(
        f"replay of {args.task} (seed {seed}, {'success' if report.success else 'FAILED'}): {len(doc['frames'])} frames, {len(report.steps)} steps"
    )
    print(f"  page size                     {size_mb:7.2f} MB   (target < {TARGETS['size_mb']:.0f} MB)")
    print(
        f"  load to ready, median of {max(1, args.runs)}    {figures['load_s_median']:7.2f} s    (target < {TARGETS['load_s']:.0f} s; in the page's own clock {figures['load_in_page_s_median']:.2f} s)"
    )
    print(
        f"  frames per second at 1x       {figures['fps_median']:7.1f}      (target >= {TARGETS['fps']:.0f}; slowest load {fps_min:.1f}; software WebGL)"
    )
    if args.screenshot:
        print(f"screenshot written to {args.screenshot}")
    if args.timeline:
        print(f"timeline written to {args.timeline}")

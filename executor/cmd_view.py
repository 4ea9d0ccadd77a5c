"""``bimanual view TRAJECTORY.json [--report REPORT.json] -o run.html``: a run's 3-D replay page.

The page is one self-contained HTML file that works offline: the robot (its URDF's
collision primitives, moved by the recorded joint values), the scene, every object
moving with the hand that holds it, the slots, toggles for the virtual wall and the
threshold bands; play / pause, a time slider, speed 0.25x-4x, previous / next step,
an orbiting camera; the step's script line, strategy and reason, each arm's status;
and a per-arm timeline (click a bar to jump there). With --timeline, the timeline is
also written as PNG.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("view", help="write a run's 3-D replay page (self-contained HTML)", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("trajectory", help="trajectory file written by: bimanual run TASK --trajectory FILE")
    p.add_argument("--report", metavar="FILE", help="the run's report (bimanual run --report) for the result line")
    p.add_argument("-o", "--out", default="run.html", help="page to write [default: run.html]")
    p.add_argument("--timeline", metavar="PNG", help="also write the per-arm timeline as PNG")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from executor.errors import InputError, check_output_paths
    from executor.view import trajectory

    check_output_paths(out=args.out, timeline=args.timeline)
    doc = trajectory.load(args.trajectory)
    report = None
    if args.report:
        try:
            report = json.loads(Path(args.report).read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise InputError(f"{args.report}: not a run report: {exc}") from None
    path = write_replay(doc, args.trajectory, args.out, report)
    print(f"replay written to {path} (open it in a browser; it needs no network)")
    if args.timeline:
        write_timeline_png(doc, args.trajectory, args.timeline)
        print(f"timeline written to {args.timeline}")
    return 0


def _robot_and_scene(doc: dict, where: str):
    from executor.errors import InputError
    from executor.view import trajectory
    from robots.errors import RobotsError
    from robots.scene import load_scene
    from robots.spec import load_robot

    try:
        spec = load_robot(doc["robot"])
    except RobotsError as exc:
        raise InputError(f"{where}: the trajectory's robot: {exc}") from None
    trajectory.check_robot(doc, spec, where)
    scene_path = Path(str(doc.get("scene", "")))
    if not scene_path.is_file():
        raise InputError(f"{where}: the trajectory's scene file is not there: {scene_path}")
    return spec, load_scene(scene_path)


def write_replay(doc: dict, where: str, out: str | Path, report: dict | None = None) -> Path:
    from executor.view.page import page_data, write_page

    spec, scene = _robot_and_scene(doc, where)
    size = write_page(out, page_data(spec, scene, doc, report))
    return Path(out).resolve() if size else Path(out)


def write_timeline_png(doc: dict, where: str, out: str | Path) -> None:
    from executor.view.page import motion_by_arm
    from executor.view.timeline import draw_timeline

    spec, _ = _robot_and_scene(doc, where)
    steps = [dict(s) for s in doc["steps"]]
    motion_by_arm(spec, doc["frames"], steps)
    draw_timeline(steps, out, title=Path(str(doc.get("task", "run"))).name)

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
    from executor.view.write import write_replay, write_timeline_png

    path = write_replay(doc, args.trajectory, args.out, report)
    print(f"replay written to {path} (open it in a browser; it needs no network)")
    if args.timeline:
        write_timeline_png(doc, args.trajectory, args.timeline)
        print(f"timeline written to {args.timeline}")
    return 0

"""``bimanual export TRAJECTORY.json -o DIR``: a run's motions in the shape controllers take.

One ROS ``trajectory_msgs/JointTrajectory`` (YAML: the message's field names and layout,
the URDF's joint names, ``time_from_start`` per point, positions, velocities,
accelerations) and one CSV (time, one column per joint) per step that moves, from a
trajectory file (``bimanual run TASK --trajectory FILE``, 20 frames per second; velocities
and accelerations by finite differences). ``bimanual run TASK --export DIR`` writes the
motions as executed instead, every control period, with the timing's own velocities.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("export", help="a trajectory file's motions as ROS JointTrajectory YAML and CSV", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("trajectory", help="trajectory file written by: bimanual run TASK --trajectory FILE")
    p.add_argument("-o", "--out", default="export", help="folder to write into (created if missing) [default: export]")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from executor.errors import check_output_dir, make_output_dir
    from executor.export import export_document
    from executor.view import trajectory

    check_output_dir("--out", args.out)
    doc = trajectory.load(args.trajectory)
    make_output_dir("--out", args.out)
    written = export_document(doc, Path(args.out))
    print(f"{len(written) // 2} motions exported to {args.out} (ROS JointTrajectory YAML and CSV, from 20 frames/s)")
    return 0

"""``bimanual reach``: a reachability map of a support surface (thesis 4.2, fig. 4.6).

An object is placed at every point of a grid over its support; the grasp is turned
about the object's z axis in 1 deg steps (as in the thesis) and the arm's IK is
solved at each angle, keeping only collision-free solutions (torso and the other arm
fixed at the scene's start configuration). The map colours each point by the
fraction of reachable grasp angles; the numbers go to a CSV file beside the image.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from executor.errors import UsageError
from executor.progress import Progress
from robots.collision import CollisionChecker
from robots.ik import IKSolver, warm_up
from robots.scene import load_scene
from robots.spec import load_robot
from robots.world import Pose


def add_parser(sub) -> None:
    p = sub.add_parser(
        "reach",
        help="reachability map of a support surface (PNG + CSV)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--scene", required=True, help="scene file, e.g. tasks/scenes/table_carafe.yaml")
    p.add_argument("--arm", choices=("left", "right"), default="right", help="arm [default: right]")
    p.add_argument("--object", help="object to move over the support [default: the scene's first object]")
    p.add_argument("--out", default="reach.png", help="image to write [default: reach.png]; the CSV goes beside it")
    p.add_argument("--grid", type=float, default=0.05, help="grid spacing [m] [default: 0.05]")
    p.add_argument("--angle-step", type=float, default=1.0, help="grasp rotation step [deg] [default: 1, as in the thesis]")
    p.add_argument("--no-collision", action="store_true", help="count IK solutions even if they collide")
    p.set_defaults(handler=run)


def reach_map(scene, spec, side: str, obj_name: str, grid: float, angle_step: float, collision_free: bool = True, progress: bool = True):
    """Rows of (x, y, reachable angles, angles) over the object's support."""
    if angle_step <= 0 or grid <= 0:
        raise UsageError("--grid and --angle-step must be positive")
    obj = scene.object(obj_name)
    support = scene.support_under(obj.pose)
    if support is None or support.shape != "box":
        raise UsageError(f"object {obj_name!r} does not rest on a box support")
    q = spec.configuration(scene.start)
    ik = IKSolver(spec, side)
    checker = CollisionChecker(spec, scene, scene.initial_state({}), moving=[spec.arm(side).group], ignore=[obj_name], wall=False)
    grasps = [g for grasp in obj.type.grasps for g in grasp.poses(angle_step)]
    margin = obj.type.footprint_radius
    hx, hy = support.size[0] / 2 - margin, support.size[1] / 2 - margin
    xs = np.arange(-hx, hx + 1e-9, grid)
    ys = np.arange(-hy, hy + 1e-9, grid)
    base = support.pose.to_se3()
    z = support.top_z()
    rows = []
    free = checker.is_free if collision_free else None
    with Progress(len(xs) * len(ys), f"reachability ({len(grasps)} grasp angles per point)", enabled=progress) as bar:
        for lx in xs:
            for ly in ys:
                p = base.act(np.array([lx, ly, 0.0]))
                pose = Pose.from_xyz_yaw(p[0], p[1], z, obj.pose.yaw).to_se3()
                n = 0
                for g in grasps:
                    if ik.solve(q, pose * g, collision_free=free, max_solutions=1).found:
                        n += 1
                rows.append((float(p[0]), float(p[1]), n, len(grasps)))
                bar.advance()
    return rows, support


def run(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene)
    spec = load_robot(scene.robot)
    if not scene.objects:
        raise UsageError(f"scene {scene.name!r} has no movable object to place")
    obj_name = args.object or next(iter(scene.objects))
    if obj_name not in scene.objects:
        raise UsageError(f"unknown object {obj_name!r}; available: {', '.join(scene.objects)}")
    warm_up()
    rows, support = reach_map(scene, spec, args.arm, obj_name, args.grid, args.angle_step, not args.no_collision)
    out = Path(args.out)
    csv_path = out.with_suffix(".csv")
    with csv_path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x_m", "y_m", "reachable_fraction", "reachable_angles", "angles"])
        for x, y, n, m in rows:
            w.writerow([f"{x:.4f}", f"{y:.4f}", f"{n / m:.4f}", n, m])
    _plot(rows, support, out, f"{scene.name}: {args.arm} arm, {obj_name}, grasp every {args.angle_step:g} deg", args.grid)
    fr = np.array([n / m for _, _, n, m in rows])
    print(f"reachability of {obj_name} on {support.name} with the {args.arm} arm: {len(rows)} points")
    print(
        f"  reachable at some angle: {np.mean(fr > 0):.1%} of the points; mean fraction of angles {fr.mean():.1%}; "
        f"all angles at {np.mean(fr >= 1):.1%} of the points"
    )
    print(f"  wrote {out} and {csv_path}")
    return 0


def _plot(rows, support, out: Path, title: str, grid: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(7, 7))
    cmap = plt.get_cmap("RdYlGn")
    for x, y, n, m in rows:
        # top view with the robot at the bottom: world y to the left, x up
        ax.add_patch(Rectangle((-y - grid / 2, x - grid / 2), grid, grid, color=cmap(n / m), ec="none"))
    cx, cy = support.pose.position[0], support.pose.position[1]
    sx, sy = support.size[0], support.size[1]
    ax.add_patch(Rectangle((-cy - sy / 2, cx - sx / 2), sy, sx, fill=False, ec="black", lw=1.5))
    ax.plot([0], [0], marker="^", color="black", ms=12)
    ax.annotate("robot", (0, 0), textcoords="offset points", xytext=(8, -4))
    ax.set_xlim(-cy - sy / 2 - 0.1, -cy + sy / 2 + 0.1)
    ax.set_ylim(-0.1, cx + sx / 2 + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("-y [m] (robot's left is to the left)")
    ax.set_ylabel("x [m] (forward)")
    ax.set_title(title)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 1))
    fig.colorbar(sm, ax=ax, label="fraction of grasp angles reachable", shrink=0.7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)

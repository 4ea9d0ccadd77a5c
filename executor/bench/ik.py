"""IK benchmark: random reachable TCP poses (FK of random in-limit arm configurations,
fixed seed, torso and the other arm at table 5.2's start), solved by the analytical
SRS solver and by damped least squares. Prints success rates, solves per second on
one core, and the worst position / orientation error over every returned solution.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from executor.argtypes import PROJECT, positive_int
from executor.progress import Progress
from robots.ik import IKSolver, warm_up
from robots.kinematics import Kinematics, pose_error
from robots.scene import load_scene
from robots.spec import load_robot

HELP = "analytical vs numerical IK: success rate, solves/s, accuracy"


def add_arguments(p) -> None:
    p.add_argument("--poses", type=positive_int, default=10000, help="random reachable poses per arm [default: 10000]")
    p.add_argument("--numerical-poses", type=positive_int, default=300, help="poses given to the numerical solver [default: 300]")
    p.add_argument("--arm", choices=("left", "right", "both"), default="both")


def poses(spec, kin, side: str, n: int, rng: np.random.Generator, start: str | None = None):
    """Random reachable TCP poses of one arm: its joints at random, the rest at ``start``
    (default: the 22-cube scene's start configuration)."""
    idx = spec.indices(spec.arm(side).group)
    q = spec.configuration(start or load_scene(PROJECT / "tasks" / "scenes" / "cubes_22.yaml").start)
    out = []
    for _ in range(n):
        qq = q.copy()
        qq[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        out.append(kin.tcp_pose(qq, side))
    return q, out


def run(args):
    spec = load_robot()
    kin = Kinematics(spec)
    warm_up()
    sides = ("left", "right") if args.arm == "both" else (args.arm,)
    rng = np.random.default_rng(args.seed)
    ok = tot = nsol = 0
    worst_p = worst_o = 0.0
    times = []
    n_ok = n_tot = 0
    n_times = []
    for side in sides:
        ik = IKSolver(spec, side)
        q, targets = poses(spec, kin, side, args.poses, rng)
        with Progress(len(targets), f"analytical IK, {side} arm") as bar:
            for T in targets:
                t0 = time.perf_counter()
                res = ik.solve(q, T)
                times.append(time.perf_counter() - t0)
                tot += 1
                if res.found:
                    ok += 1
                    nsol += len(res.solutions)
                    for s in res.solutions:
                        qq = q.copy()
                        qq[ik.idx] = s
                        pe, oe = pose_error(kin.tcp_pose(qq, side), T)
                        worst_p, worst_o = max(worst_p, pe), max(worst_o, oe)
                bar.advance()
        num = IKSolver(spec, side, method="dls")
        with Progress(min(args.numerical_poses, len(targets)), f"numerical IK, {side} arm") as bar:
            for T in targets[: args.numerical_poses]:
                t0 = time.perf_counter()
                res = num.solve(q, T, seed=args.seed)
                n_times.append(time.perf_counter() - t0)
                n_tot += 1
                n_ok += res.found
                bar.advance()
    a_rate = 1.0 / statistics.median(times)
    n_rate = 1.0 / statistics.median(n_times) if n_times else float("nan")
    figures = {
        "analytical_success_rate": ok / tot,
        "analytical_solves_per_s": a_rate,
        "analytical_mean_solutions": nsol / max(ok, 1),
        "analytical_max_position_error_m": worst_p,
        "analytical_max_orientation_error_rad": worst_o,
        "numerical_success_rate": n_ok / max(n_tot, 1),
        "numerical_solves_per_s": n_rate,
        "poses": tot,
    }
    print(f"IK benchmark: {tot} random reachable poses ({', '.join(sides)} arm), seed {args.seed}")
    print(
        f"  analytical (SRS, arm-angle sweep): success {ok / tot:.4%}, median {a_rate:,.0f} solves/s, "
        f"{nsol / max(ok, 1):.0f} solutions per pose"
    )
    print(f"    worst error over all {nsol} solutions: position {worst_p:.1e} m, orientation {worst_o:.1e} rad")
    print(f"  numerical (damped least squares): success {n_ok / max(n_tot, 1):.2%} of {n_tot}, median {n_rate:,.0f} solves/s")
    print(f"  analytical / numerical speed: {a_rate / n_rate:.0f}x")
    print("  thesis: IKFast with its free joint iterated; no timing published")
    return figures, {}

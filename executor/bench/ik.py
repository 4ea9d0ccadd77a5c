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
from robots.spec import DEFAULT_ROBOT, load_robot

HELP = "analytical vs numerical IK: success rate, solves/s, accuracy"
SCENE = PROJECT / "tasks" / "scenes" / "cubes_22.yaml"


def add_arguments(p) -> None:
    p.add_argument("--robot", default=DEFAULT_ROBOT, help=f"robot name (a folder under robots/) [default: {DEFAULT_ROBOT}]")
    p.add_argument("--poses", type=positive_int, default=10000, help="random reachable poses per arm [default: 10000]")
    p.add_argument(
        "--numerical-poses",
        type=positive_int,
        default=300,
        help="poses also given to the numerical solver where an arm is SRS [default: 300]",
    )
    p.add_argument("--arm", choices=("left", "right", "both"), default="both")


def poses(spec, kin, side: str, n: int, rng: np.random.Generator, start: str | None = None):
    """Random reachable TCP poses of one arm: its joints at random, the rest at ``start``
    (default: the 22-cube scene's start for the default robot, else the profile's first
    named configuration)."""
    idx = spec.indices(spec.arm(side).group)
    if start is None:
        start = load_scene(SCENE).start if spec.name == DEFAULT_ROBOT else next(iter(spec.configurations))
    q = spec.configuration(start)
    out = []
    for _ in range(n):
        qq = q.copy()
        qq[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        out.append(kin.tcp_pose(qq, side))
    return q, out


class _Tally:
    """Success, solve times and the worst error of one solver over a set of poses."""

    def __init__(self) -> None:
        self.ok = self.tot = self.nsol = 0
        self.worst_p = self.worst_o = 0.0
        self.times: list[float] = []

    def run(self, ik, q, targets, kin, side, label, seed=0) -> None:
        with Progress(len(targets), label) as bar:
            for T in targets:
                t0 = time.perf_counter()
                res = ik.solve(q, T, seed=seed)
                self.times.append(time.perf_counter() - t0)
                self.tot += 1
                if res.found:
                    self.ok += 1
                    self.nsol += len(res.solutions)
                    for sol in res.solutions:
                        qq = q.copy()
                        qq[ik.idx] = sol
                        pe, oe = pose_error(kin.tcp_pose(qq, side), T)
                        self.worst_p, self.worst_o = max(self.worst_p, pe), max(self.worst_o, oe)
                bar.advance()

    @property
    def rate(self) -> float:
        """Throughput over the batch: solves / total time [1/s] (issue 20.16: not 1 / median)."""
        return len(self.times) / sum(self.times) if self.times else float("nan")

    @property
    def median_us(self) -> float:
        return 1e6 * statistics.median(self.times) if self.times else float("nan")

    @property
    def success(self) -> float:
        return self.ok / max(self.tot, 1)


def run(args):
    spec = load_robot(args.robot)
    kin = Kinematics(spec)
    warm_up()
    sides = ("left", "right") if args.arm == "both" else (args.arm,)
    rng = np.random.default_rng(args.seed)
    main: dict[str, _Tally] = {}
    numerical = _Tally()
    for side in sides:
        ik = IKSolver(spec, side)
        q, targets = poses(spec, kin, side, args.poses, rng)
        main.setdefault(ik.method, _Tally()).run(ik, q, targets, kin, side, f"{ik.method} IK, {side} arm", args.seed)
        if ik.method == "srs":  # the numerical solver beside it, on the first poses
            numerical.run(
                IKSolver(spec, side, method="dls"), q, targets[: args.numerical_poses], kin, side, f"numerical IK, {side} arm", args.seed
            )
    figures: dict[str, float] = {}
    print(f"IK benchmark, {spec.name}: {args.poses} random reachable poses per arm ({', '.join(sides)}), seed {args.seed}")
    names = {"srs": "analytical (SRS, arm-angle sweep)", "dls": "numerical (damped least squares, compiled, restarts)"}
    for method, t in main.items():
        key = "analytical" if method == "srs" else "numerical"
        figures.update({f"{key}_success_rate": t.success, f"{key}_solves_per_s": t.rate, f"{key}_max_position_error_m": t.worst_p,
                        f"{key}_max_orientation_error_rad": t.worst_o, f"{key}_poses": t.tot})  # fmt: skip
        print(
            f"  {names[method]}: success {t.success:.4%} of {t.tot}, {t.rate:,.0f} solves/s over the batch (median solve "
            f"{t.median_us:,.0f} us), {t.nsol / max(t.ok, 1):.0f} solutions per pose"
        )
        print(f"    worst error over all {t.nsol} solutions: position {t.worst_p:.1e} m, orientation {t.worst_o:.1e} rad")
    if numerical.tot:
        figures.update({"numerical_success_rate": numerical.success, "numerical_solves_per_s": numerical.rate})
        print(f"  numerical (damped least squares) on the first {args.numerical_poses} poses per arm: success {numerical.success:.2%} "
              f"of {numerical.tot}, {numerical.rate:,.0f} solves/s over the batch; analytical / numerical speed "
              f"{main['srs'].rate / numerical.rate:.0f}x")  # fmt: skip
    print("  targets (issue 13): >= 99.5 % success, >= 2,000 solves/s; thesis: IKFast with its free joint iterated, no timing published")
    return figures, {}

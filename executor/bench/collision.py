"""Collision benchmark: random configurations of both arms (torso, head and hands at
the scene's start configuration) checked in a scene with its wall, for the full
robot and for one moving arm (per-group mode), with both back-ends: pinocchio's
dynamic-AABB-tree broad phase and the plain list of active pairs.
"""

from __future__ import annotations

import time

import numpy as np

from executor.argtypes import PROJECT, positive_int
from executor.progress import Progress
from robots.collision import BACKENDS, CollisionChecker
from robots.scene import load_scene
from robots.spec import load_robot

HELP = "collision checks per second: full robot and per arm, both back-ends"


def add_arguments(p) -> None:
    p.add_argument(
        "--scene",
        default=str(PROJECT / "tasks/scenes/cubes_22.yaml"),
        help="scene file [default: the project's tasks/scenes/cubes_22.yaml]",
    )
    p.add_argument("--checks", type=positive_int, default=20000, help="configurations per measurement [default: 20000]")
    p.add_argument("--repeats", type=positive_int, default=3, help="repetitions; the median is reported [default: 3]")


def _rate(checker: CollisionChecker, Q: list[np.ndarray], repeats: int) -> tuple[float, float]:
    rates = []
    free = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        free = sum(checker.is_free(q) for q in Q)
        rates.append(len(Q) / (time.perf_counter() - t0))
    return float(np.median(rates)), free / len(Q)


def run(args):
    spec = load_robot()
    scene = load_scene(args.scene)
    q0 = spec.configuration(scene.start)
    rng = np.random.default_rng(args.seed)
    idx = np.concatenate([spec.indices(g) for g in spec.arm_groups])
    Q = []
    for _ in range(args.checks):
        q = q0.copy()
        q[idx] = rng.uniform(spec.lower[idx], spec.upper[idx])
        Q.append(q)
    state = scene.initial_state({})
    figures: dict[str, float] = {}
    print(
        f"collision benchmark: {scene.name} ({len(scene.obstacles)} obstacles, {len(scene.objects)} objects, wall on), "
        f"{args.checks} random two-arm configurations, median of {args.repeats}"
    )
    with Progress(2 * len(BACKENDS), "collision benchmark") as bar:
        for backend in BACKENDS:
            for mode, moving in (("full", None), ("group", [spec.arm("right").group])):
                checker = CollisionChecker(spec, scene, state, wall=True, moving=moving, backend=backend)
                rate, free = _rate(checker, Q, args.repeats)
                figures[f"{backend}_{mode}_checks_per_s"] = rate
                figures[f"{backend}_{mode}_pairs"] = checker.n_pairs
                figures[f"{mode}_free_fraction"] = free
                bar.advance()
    best = max(BACKENDS, key=lambda b: figures[f"{b}_full_checks_per_s"])
    figures["full_checks_per_s"] = figures[f"{best}_full_checks_per_s"]
    figures["group_checks_per_s"] = figures[f"{best}_group_checks_per_s"]
    for backend in BACKENDS:
        print(
            f"  {backend:10s} full robot: {figures[f'{backend}_full_checks_per_s']:9,.0f} checks/s ({figures[f'{backend}_full_pairs']:.0f} pairs)"
            f"   right arm only: {figures[f'{backend}_group_checks_per_s']:9,.0f} checks/s ({figures[f'{backend}_group_pairs']:.0f} pairs)"
        )
    other = next(b for b in BACKENDS if b != best)
    print(
        f"  default back-end {best}: {figures[f'{best}_full_checks_per_s'] / figures[f'{other}_full_checks_per_s']:.1f}x the {other} back-end (full robot)"
    )
    print(
        f"  collision-free fraction of the samples: full {figures['full_free_fraction']:.1%}, right arm {figures['group_free_fraction']:.1%}"
    )
    return figures, {}

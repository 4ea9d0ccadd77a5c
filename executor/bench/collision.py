"""Collision benchmark: random configurations of both arms (torso, head and hands at
the scene's start configuration) checked in a scene with its wall, for the full
robot and for one moving arm (per-group mode), with both coal back-ends: pinocchio's
dynamic-AABB-tree broad phase and the plain list of active pairs.

Then (issue 14) states checked along random edges -- from a free configuration, both arms
moved by a random step, every state at 1 deg checked until the first collision -- with coal
(state by state) and the fast core (robots/fastcollide.py: the whole edge in one call),
side by side with the ratio; ``--objects N`` generates a scene of N cubes on the three
tables (seeded) to show how the cost grows with the scene.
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
GRID_STEP_M = 0.08  # generated cubes (6 cm) on a grid of this step over the tables
MAX_GENERATED = 224  # how many that grid holds in the 22-cube scene


def add_arguments(p) -> None:
    p.add_argument(
        "--scene",
        default=str(PROJECT / "tasks/scenes/cubes_22.yaml"),
        help="scene file [default: the project's tasks/scenes/cubes_22.yaml]",
    )
    p.add_argument("--checks", type=positive_int, default=20000, help="configurations per measurement [default: 20000]")
    p.add_argument("--repeats", type=positive_int, default=3, help="repetitions; the median is reported [default: 3]")
    p.add_argument("--edges", type=positive_int, default=300, help="random edges for the along-edges comparison [default: 300]")
    p.add_argument(
        "--objects",
        default="",
        help="comma-separated scene sizes: cubes generated on the tables for the along-edges comparison, e.g. 22,100,210 "
        "[default: only the --scene]",
    )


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
    generated = [(f"{n} cubes (generated)", generated_scene(scene, n, args.seed)) for n in _sizes(args.objects)]  # bad sizes fail first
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
    scenes = [(scene.name, scene), *generated]
    print(f"along random edges (1 deg resolution, {args.edges} edges of both arms, the median of {args.repeats}):")
    from robots import fast_lanes

    for name, sc in scenes:
        rates, agree = edge_rates(spec, sc, args.edges, args.repeats, args.seed)
        key = "edges" if sc is scene else f"edges_{len(sc.objects)}"
        figures[f"{key}_coal_states_per_s"], figures[f"{key}_fast_states_per_s"] = rates["coal"], rates["fast"]
        line = f"  {name:24s} coal {rates['coal']:9,.0f}   fast state by state {rates['scalar']:9,.0f}"
        if "lanes" in rates:
            figures[f"{key}_scalar_states_per_s"] = rates["scalar"]
            figures[f"{key}_lanes_over_scalar"] = rates["lanes"] / rates["scalar"]
            line += f"   in SIMD lanes {rates['lanes']:10,.0f} ({rates['lanes'] / rates['scalar']:.1f}x state by state)"
        print(f"{line}   states/s; fast {rates['fast'] / rates['coal']:5.1f}x coal (same verdict on {agree:.0%} of the edges)")
    base = figures["edges_fast_states_per_s"]
    for key in sorted(k for k in figures if k.startswith("edges_") and k.endswith("_fast_states_per_s") and k[6].isdigit()):
        n = key.split("_")[1]
        figures[f"edges_{n}_fast_slowdown"] = base / figures[key]
        print(f"  fast core with {n} cubes: {figures[f'edges_{n}_fast_slowdown']:.2f}x slower than in {scene.name}")
    asm = fast_lanes.vector_instructions()
    if not fast_lanes.AVAILABLE:
        print("  SIMD lanes: not built (make builds robots/lanes.c; it needs a C compiler): every edge state by state")
    elif asm is not None:
        figures["lanes_packed_instructions"], figures["lanes_scalar_instructions"] = asm
        print(f"  the lanes library's machine code: {asm[0]} packed AVX double instructions (ymm), {asm[1]} scalar ones (objdump -d)")
    print("  targets: issue 14, >= 500,000 states/s with the fast core in the 22-cube scene, at 210 objects at most 2x slower;"
          " issue 24, >= 5,000,000 states/s, flat within 1.5x from 22 to 210")  # fmt: skip
    return figures, {}


def _sizes(text: str) -> list[int]:
    from executor.errors import UsageError

    out = []
    for t in (x.strip() for x in text.split(",") if x.strip()):
        if not t.isdigit() or not 0 < int(t) <= MAX_GENERATED:
            raise UsageError(f"--objects takes numbers of cubes from 1 to {MAX_GENERATED} (the tables' grid), got {t!r}")
        out.append(int(t))
    return out


def generated_scene(base, n: int, seed: int):
    """``base`` with its objects replaced by n cubes on a grid over its supports (seeded choice of cells)."""
    import dataclasses
    from types import MappingProxyType

    from robots.scene import OBJECT_TYPES, MovableObject
    from robots.world import Pose

    cells = []
    for sup in base.supports:
        x, y, _ = sup.pose.position
        hx, hy = sup.size[0] / 2 - 0.05, sup.size[1] / 2 - 0.05
        for cx in np.arange(x - hx, x + hx + 1e-9, GRID_STEP_M):
            for cy in np.arange(y - hy, y + hy + 1e-9, GRID_STEP_M):
                if sup.contains_xy(cx, cy, 0.04) and all(abs(cx - a) > 0.07 or abs(cy - b) > 0.07 for a, b, _ in cells):
                    cells.append((float(cx), float(cy), sup.top_z()))
    if n > len(cells):
        from executor.errors import UsageError

        raise UsageError(f"{base.name}'s tables hold {len(cells)} generated cubes, not {n}")
    rng = np.random.default_rng(seed)
    chosen = rng.choice(len(cells), size=n, replace=False)
    cube = OBJECT_TYPES["cube"]
    objects = {f"cube_{k}": MovableObject(f"cube_{k}", cube, Pose.from_xyz_yaw(*cells[c])) for k, c in enumerate(sorted(chosen))}
    return dataclasses.replace(base, objects=MappingProxyType(objects), slots=MappingProxyType({}))


def edge_rates(spec, scene, n_edges: int, repeats: int, seed: int) -> tuple[dict[str, float], float]:
    """States per second along the same random edges with coal, the fast core state by state
    ("scalar") and in SIMD lanes ("lanes", where built), "fast" the fast core as it runs; and
    the share of edges coal and the fast core judge alike (the fast one may only add
    collisions, never miss one). The two fast kernels must agree on every edge."""
    from planners.smoothing import segment_states
    from robots.fastcollide import FastChecker

    chk = CollisionChecker(spec, scene, scene.initial_state({}), wall=False, moving=list(spec.arm_groups))
    fast = FastChecker(chk)
    rng = np.random.default_rng(seed)
    q0 = spec.configuration(scene.start)
    idx = np.concatenate([spec.indices(g) for g in spec.arm_groups])
    edges = []
    while len(edges) < n_edges:
        a = q0.copy()
        a[idx] = np.clip(q0[idx] + rng.normal(0.0, 0.5, len(idx)), spec.lower[idx], spec.upper[idx])
        if not chk.is_free(a):
            continue
        b = np.clip(a[idx] + rng.normal(0.0, 0.3, len(idx)), spec.lower[idx], spec.upper[idx])
        edges.append((a, b))
    res = np.radians(1.0)

    def coal_edges():
        verdicts, states = [], 0
        q = q0.copy()
        for a, b in edges:
            ok = True
            q[:] = a
            for st in segment_states(a[idx], b, res):
                q[idx] = st
                states += 1
                if not chk.is_free(q):
                    ok = False
                    break
            verdicts.append(ok)
        return verdicts, states

    def fast_edges(lanes):
        def check():
            fast.lanes = lanes
            fast.n_checks = 0
            verdicts = [fast.edge_free(a, idx, a[idx], b, res) for a, b in edges]
            return verdicts, fast.n_checks

        return check

    kernels = [("coal", coal_edges), ("scalar", fast_edges(False))] + ([("lanes", fast_edges(True))] if fast.lanes else [])
    rates = {}
    verdicts = {}
    for name, fn in kernels:
        fn()  # compile or load the kernel first
        rs = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            verdicts[name], states = fn()
            rs.append(states / (time.perf_counter() - t0))
        rates[name] = float(np.median(rs))
    fast_name = kernels[-1][0]
    rates["fast"] = rates[fast_name]
    if fast_name == "lanes" and verdicts["lanes"] != verdicts["scalar"]:
        raise AssertionError("the SIMD lanes and the state-by-state kernel judged some edge differently")
    missed = sum(f and not c for f, c in zip(verdicts[fast_name], verdicts["coal"], strict=True))
    if missed:
        raise AssertionError(f"the fast core found {missed} edges free that coal finds colliding")
    agree = float(np.mean([f == c for f, c in zip(verdicts[fast_name], verdicts["coal"], strict=True)]))
    return rates, agree

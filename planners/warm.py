"""Every numba kernel compiled into its cache once, at install (``make pyc``), on two cores.

numba compiles a kernel on its first call and keeps the machine code in its cache
(robots/jit.py); on a fresh clone that first call cost ~120 s of one core, paid inside
whatever ran first -- a test, a benchmark's timing, or every planner worker at once, each
compiling the same kernels. Here they are compiled before anything is timed, in two
processes that share no kernel worth mentioning (measured cold: the collision group ~70 s,
the search group ~55 s, ~125 s one after the other).

    python -m planners.warm           # both groups, in parallel
    python -m planners.warm collision # one group, in this process
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np

GROUPS = ("collision", "search")


def compile_group(name: str) -> None:
    """Call each kernel of group ``name`` once with the argument types planning gives it."""
    from planners.motion import MotionPlanner
    from robots.collision import CollisionChecker
    from robots.fastcollide import FastChecker
    from robots.scene import load_scene
    from robots.spec import load_robot

    spec = load_robot()
    scene = load_scene(Path(__file__).resolve().parent.parent / "tasks" / "scenes" / "dlr_logo.yaml")
    planner = MotionPlanner(spec, scene)
    q0 = spec.configuration(scene.start)
    side = next(iter(spec.arms))
    arm = spec.indices(spec.arm(side).group)
    fast = FastChecker(CollisionChecker(spec, scene, scene.initial_state({})))
    if name == "collision":
        from robots import ik, srs_kernel

        ik.warm_up(srs_kernel.srs_solve)  # the JIT kernel itself, also where the ahead-of-time module serves
        dls = ik.DLSSolver(spec, side)
        tcp, base = dls.frames(q0)
        dls.solve(q0, tcp, None, base=base)
        dls.move(q0, tcp, weight=1.0, tol_p=1e-4, tol_r=1e-3, damping=1e-3, max_iter=2)
        fast.is_free(q0)
        fast.edge_free(q0, arm[:2], q0[arm[:2]], q0[arm[:2]] + 0.01, 0.005)
        planner._lifts_compiled(fast, q0, arm, [side], {side: arm}, q0[arm], q0[arm], (0.5,), 1, 0.02)
    else:  # search
        from planners import rrt_kernel

        a = q0[arm]
        fast.polyline_free(q0, arm, np.array([a, a + 0.01]), 0.005)
        rrt_kernel.search(fast, arm, q0, a, [a], spec.lower[arm], spec.upper[arm], 0.5, 0.02, 0, time.perf_counter())
        rrt_kernel.smoothed(fast, arm, q0, np.array([a, a, a]), spec.velocity[arm], 0.02, 0)


def main(argv: list[str]) -> int:
    if unknown := [g for g in argv if g not in GROUPS]:
        print(f"planners.warm: unknown group {unknown[0]!r}; groups: {', '.join(GROUPS)}", file=sys.stderr)
        return 2
    if argv:
        for name in argv:
            compile_group(name)
        return 0
    t0 = time.perf_counter()
    procs = {g: subprocess.Popen([sys.executable, "-m", "planners.warm", g]) for g in GROUPS}
    failed = [g for g, p in procs.items() if p.wait() != 0]
    if failed:
        print(f"planners.warm: compiling the {' and '.join(failed)} kernels failed (see above)", file=sys.stderr)
        return 1
    print(f"numba kernels compiled into their cache in {time.perf_counter() - t0:.0f} s ({', '.join(GROUPS)} in parallel)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

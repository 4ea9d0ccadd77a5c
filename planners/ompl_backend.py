"""OMPL 2.x (nanobind bindings) as the geometric planning back-end.

What the bindings need from us, and why:

* **Seeding.** ``ompl.util.RNG.setSeed`` seeds the generator of every RNG created
  afterwards; we call it before building a fresh ``SpaceInformation`` and planner for
  each request, so the same request and seed give the same path. OMPL then logs
  "Random number generation already started" -- harmless for that reason, and hidden
  with the rest of OMPL's log unless ``--verbose``.
* **PRM and the GIL.** OMPL's PRM adds further goal samples in a second C++ thread
  that calls our Python validity checker while the calling thread holds the GIL (the
  binding does not release it): it deadlocks with more than one goal state. PRM is
  therefore given the nearest goal configuration only; the other planners get the
  whole goal set.
* **Leak report at exit.** nanobind prints "leaked instances" at interpreter exit for
  any OMPL object still alive then. We keep no OMPL object beyond a request except
  PRM's cached roadmaps, which an ``atexit`` hook releases -- the report's cause is
  removed rather than silenced.
"""

from __future__ import annotations

import atexit
import gc
import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from planners.errors import InvalidRequestError

log = logging.getLogger(__name__)

PLANNERS: dict[str, Callable] = {
    "RRTConnect": og.RRTConnect,  # the thesis' BiRRT
    "PRM": og.PRM,  # roadmap kept and reused while the world is unchanged (2.2.1.3)
    "RRTstar": og.RRTstar,
    "BITstar": og.BITstar,
    "AORRTC": og.AORRTC,
}
#: asymptotically optimal planners: they use their whole time budget to improve
ANYTIME = frozenset({"RRTstar", "BITstar", "AORRTC"})
#: time an anytime planner is given at most [s]; the deadline still caps it
ANYTIME_BUDGET_S = 0.5

_log_configured = False


def configure_logging(verbose: bool | None = None) -> None:
    """OMPL's own log lines only with --verbose (BIMANUAL_VERBOSE=1)."""
    global _log_configured
    if verbose is None:
        verbose = os.environ.get("BIMANUAL_VERBOSE") == "1"
    ou.setLogLevel(ou.LOG_INFO if verbose else ou.LOG_NONE)
    _log_configured = True


@dataclass
class _Roadmap:
    si: ob.SpaceInformation
    planner: og.PRM
    queries: int = 0


_ROADMAPS: dict[tuple, _Roadmap] = {}


def clear_roadmaps() -> None:
    """Drop every cached PRM roadmap (they hold OMPL objects)."""
    _ROADMAPS.clear()
    gc.collect()


atexit.register(clear_roadmaps)


@dataclass
class GeometricResult:
    solved: bool
    exact: bool
    path: np.ndarray  # (k, n)
    planning_s: float
    timed_out: bool


def _space_info(lower: np.ndarray, upper: np.ndarray, is_valid: Callable[[np.ndarray], bool], resolution_rad: float) -> ob.SpaceInformation:
    n = len(lower)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    buf = np.empty(n)

    def valid(state) -> bool:
        for i in range(n):
            buf[i] = state[i]
        return is_valid(buf)

    si.setStateValidityChecker(valid)
    # OMPL interpolates by L2 distance: a step of resolution_rad moves no joint further
    si.setStateValidityCheckingResolution(resolution_rad / space.getMaximumExtent())
    si.setup()
    return si


def _state(si: ob.SpaceInformation, q: np.ndarray):
    s = si.allocState()
    for i, v in enumerate(q):
        s[i] = float(v)
    return s


def _path_array(path, n: int) -> np.ndarray:
    return np.array([[path.getState(i)[j] for j in range(n)] for i in range(path.getStateCount())])


def plan_geometric(
    name: str,
    lower: np.ndarray,
    upper: np.ndarray,
    is_valid: Callable[[np.ndarray], bool],
    start: np.ndarray,
    goals: list[np.ndarray],
    *,
    resolution_rad: float,
    time_s: float,
    seed: int,
    roadmap_key: tuple | None = None,
) -> GeometricResult:
    """Plan from start to any of the goals with an OMPL planner within ``time_s``."""
    if name not in PLANNERS:
        raise InvalidRequestError(f"unknown planner {name!r}; available: {', '.join(PLANNERS)}")
    if not _log_configured:
        configure_logging()
    n = len(start)
    ou.RNG.setSeed(int(seed) & 0x7FFFFFFF or 1)
    if name == "PRM" and roadmap_key is not None and roadmap_key in _ROADMAPS:
        rm = _ROADMAPS[roadmap_key]
        si, planner = rm.si, rm.planner
        planner.clearQuery()
        rm.queries += 1
    else:
        si = _space_info(lower, upper, is_valid, resolution_rad)
        planner = PLANNERS[name](si)
        if name == "PRM" and roadmap_key is not None:
            _ROADMAPS[roadmap_key] = _Roadmap(si, planner)
    pdef = ob.ProblemDefinition(si)
    pdef.addStartState(_state(si, start))
    if name == "PRM" or len(goals) == 1:
        pdef.setGoalState(_state(si, goals[0]))
    else:
        gs = ob.GoalStates(si)
        for g in goals:
            gs.addState(_state(si, g))
        pdef.setGoal(gs)
    planner.setProblemDefinition(pdef)
    planner.setup()
    budget = min(time_s, ANYTIME_BUDGET_S) if name in ANYTIME else time_s
    t0 = time.perf_counter()
    status = planner.solve(max(budget, 1e-3))
    elapsed = time.perf_counter() - t0
    exact = pdef.hasExactSolution()
    text = str(status)
    if not exact:
        return GeometricResult(
            False, False, np.empty((0, n)), elapsed, "Timeout" in text or "timeout" in text.lower() or elapsed >= budget * 0.95
        )
    path = _path_array(pdef.getSolutionPath(), n)
    return GeometricResult(True, True, path, elapsed, False)

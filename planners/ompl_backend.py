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
  therefore given one goal configuration per query, the nearest few in turn on the
  same (growing) roadmap; the other planners get the whole goal set at once.
* **Leak report at exit.** nanobind prints "leaked instances" at interpreter exit for
  any OMPL object still alive then. We keep no OMPL object beyond a request except
  PRM's cached roadmaps, which an ``atexit`` hook releases -- the report's cause is
  removed rather than silenced.
"""

from __future__ import annotations

import atexit
import gc
import logging
import math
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
#: asymptotically optimal planners: they would use their whole time to improve
ANYTIME = frozenset({"RRTstar", "BITstar", "AORRTC"})
#: an anytime planner stops once it has a solution and this much time has passed [s]
#: (or at the deadline)
ANYTIME_BUDGET_S = 0.5
#: goal configurations PRM tries in turn, sharing its time budget
PRM_GOAL_ATTEMPTS = 4
#: RRTConnect's extension step [rad]. OMPL's default (20 % of the space's extent) is
#: ~2.6 rad for one 7-DOF arm, and most such long extensions end in the table or the
#: shelf; measured with `bimanual bench planning` (8 runs each): shelf 25 % -> 75 %
#: success, obstacle case 3 62 % -> 88 %, 14-DOF transit median 0.27 -> 0.20 s.
RRT_CONNECT_RANGE_RAD = 0.5
#: RRTConnect's run time is heavy-tailed in narrow passages (the shelf: most seeds within a
#: second, one in twenty past ten): it restarts with the next seed after this many polls of
#: its termination condition (one or a few per iteration), then after twice as many, and so
#: on -- counted, not timed, so that the same seed gives the same path on any machine
RESTART_POLLS = 100_000

_log_configured = False


def _anytime_stop(watched: list, end: float):
    """A termination condition: at ``end``, or ANYTIME_BUDGET_S after the first solution
    of the planner in ``watched`` (a list, so that the caller can let go of it)."""
    first: list[float] = []

    def stop() -> bool:
        now = time.perf_counter()
        if now >= end or not watched:
            return True
        if not first and math.isfinite(watched[0].bestCost().value()):
            first.append(now)
        return bool(first) and now >= first[0] + ANYTIME_BUDGET_S

    return stop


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
    path: np.ndarray  # (k, n)
    planning_s: float
    timed_out: bool
    restarts: int = 0  # RRTConnect runs begun again with the next seed (RESTART_POLLS)


def _counted_stop(budget: int, end: float, count: list[int]):
    """A termination condition: after ``budget`` polls (one or more per planner iteration) or at ``end``."""

    def stop() -> bool:
        count[0] += 1
        return count[0] >= budget or time.perf_counter() >= end

    return stop


class _EdgeValidator(ob.MotionValidator):
    """OMPL's motion validator handing a whole edge to one call (the fast collision core checks
    every state of it at the resolution, in bisection order); planners then make one Python
    call per edge instead of one per state."""

    def __init__(self, si: ob.SpaceInformation, n: int, motion_free: Callable[[np.ndarray, np.ndarray], bool]) -> None:
        super().__init__(si)
        self.n, self.motion_free = n, motion_free
        self.a, self.b = np.empty(n), np.empty(n)

    def checkMotion(self, s1, s2) -> bool:
        for i in range(self.n):
            self.a[i], self.b[i] = s1[i], s2[i]
        return bool(self.motion_free(self.a, self.b))  # a numpy bool is not a bool to the binding


_VALIDATORS: list = []


def _space_info(
    lower: np.ndarray, upper: np.ndarray, is_valid: Callable[[np.ndarray], bool], resolution_rad: float, motion_free=None
) -> ob.SpaceInformation:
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
    if motion_free is not None:
        validator = _EdgeValidator(si, n, motion_free)
        si.setMotionValidator(validator)
        _VALIDATORS.append(validator)  # the binding does not keep the Python object alive
        del _VALIDATORS[:-8]
    si.setup()
    return si


def _state(si: ob.SpaceInformation, q: np.ndarray):
    s = si.allocState()
    for i, v in enumerate(q):
        s[i] = float(v)
    return s


def _problem(si: ob.SpaceInformation, start: np.ndarray, goals: list[np.ndarray]) -> ob.ProblemDefinition:
    pdef = ob.ProblemDefinition(si)
    pdef.addStartState(_state(si, start))
    if len(goals) == 1:
        pdef.setGoalState(_state(si, goals[0]))
    else:
        gs = ob.GoalStates(si)
        for g in goals:
            gs.addState(_state(si, g))
        pdef.setGoal(gs)
    return pdef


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
    motion_free: Callable[[np.ndarray, np.ndarray], bool] | None = None,
) -> GeometricResult:
    """Plan from start to any of the goals with an OMPL planner within ``time_s``; ``motion_free``
    (a whole edge free) makes OMPL check edges through it instead of state by state."""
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
        si = _space_info(lower, upper, is_valid, resolution_rad, motion_free)
        planner = PLANNERS[name](si)
        if name == "RRTConnect":
            planner.setRange(RRT_CONNECT_RANGE_RAD)
        if name == "PRM" and roadmap_key is not None:
            _ROADMAPS[roadmap_key] = _Roadmap(si, planner)
    budget = time_s
    restarts = 0
    t0 = time.perf_counter()
    if name == "PRM":
        # one goal per query (see the module doc); the roadmap grows across the
        # attempts, so each further goal starts from everything learnt so far
        attempts = goals[:PRM_GOAL_ATTEMPTS]
        for k, g in enumerate(attempts):
            left = budget - (time.perf_counter() - t0)
            if left <= 1e-3:
                break
            if k:
                planner.clearQuery()
            pdef = _problem(si, start, [g])
            planner.setProblemDefinition(pdef)
            planner.setup()
            planner.solve(max(left / (len(attempts) - k), 1e-3))
            if pdef.hasExactSolution():
                break
    else:
        pdef = _problem(si, start, goals)
        planner.setProblemDefinition(pdef)
        planner.setup()
        if name in ANYTIME:
            # RRT* and BIT* hand their solution to the problem only when solve() ends, so
            # "solved" cannot be read from it meanwhile (and the binding cannot take the
            # intermediate-solution callback): the condition polls the planner's best cost,
            # notes when it first became finite, and stops ANYTIME_BUDGET_S later (or at
            # the deadline)
            watched = [planner]  # emptied after solve(): the condition must not keep the planner alive
            ptc = ob.PlannerTerminationCondition(_anytime_stop(watched, t0 + budget))
            planner.solve(ptc)
            watched.clear()
            del ptc
        elif name == "RRTConnect":
            limit, end = RESTART_POLLS, t0 + max(budget, 1e-3)
            while True:
                count = [0]
                ptc = ob.PlannerTerminationCondition(_counted_stop(limit, end, count))
                planner.solve(ptc)
                del ptc
                if pdef.hasExactSolution() or time.perf_counter() >= end:
                    break
                restarts += 1  # a fresh tree from the next seed, with twice the iterations
                limit *= 2
                ou.RNG.setSeed((int(seed) + restarts) & 0x7FFFFFFF or 1)
                planner = PLANNERS[name](si)
                planner.setRange(RRT_CONNECT_RANGE_RAD)
                pdef = _problem(si, start, goals)
                planner.setProblemDefinition(pdef)
                planner.setup()
        else:
            planner.solve(ob.timedPlannerTerminationCondition(max(budget, 1e-3)))
    elapsed = time.perf_counter() - t0
    if not pdef.hasExactSolution():
        return GeometricResult(False, np.empty((0, n)), elapsed, elapsed >= budget * 0.95, restarts)
    path = _path_array(pdef.getSolutionPath(), n)
    return GeometricResult(True, path, elapsed, False, restarts)

"""``MotionPlanner.plan``: a planning request in, a verified timed trajectory out.

Phases: start check -> goal set (IK for pose goals, collision filter) -> straight
line -> OMPL planner -> smoothing -> Ruckig timing -> verification (every limit, and
collisions at the resolution along the sampled trajectory). Expected failures are
statuses, never exceptions.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import logging
import time

import numpy as np
import pinocchio as pin

from planners import approach
from planners.blend import MAX_DEVIATION_RAD, continuous_duration, distances_to_segment, time_continuous
from planners.errors import InvalidRequestError
from planners.ompl_backend import PLANNERS, RRT_CONNECT_RANGE_RAD, GeometricResult, plan_geometric
from planners.request import COLLISION_BACKENDS, SEARCHES, JointGoal, PlanRequest, PlanResult, PlanStatus, PoseGoal, Timings
from planners.smoothing import segment_states, smooth
from planners.timing import DEFAULT_DT, limit_violations, rest_to_rest_s, time_parameterize
from planners.trajectory import Trajectory
from robots.collision import CollisionChecker
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.scene import Scene
from robots.spec import RobotSpec

log = logging.getLogger(__name__)

TIMINGS = ("continuous", "segments")  # see PlanRequest.timing

MAX_GOALS = 16  # goal configurations handed to the planner (nearest first)
STRAIGHT_LINE_GOALS = 4  # goals tried with the direct segment first
LIFTED_CANDIDATES = 4  # free over-the-top paths compared by their timed duration
OVER_THE_TOP_TRIES = 240  # candidate over-the-top paths at most, before the search
LIFTS_M = tuple(
    sorted(
        ((dx, dy, dz) for dz in (0.03, 0.06, 0.1, 0.15, 0.2, 0.3) for dx in (0.0, -0.1, 0.1, -0.2, 0.2) for dy in (0.0, -0.1, 0.1)),
        key=lambda o: (o[0] ** 2 + o[1] ** 2 + o[2] ** 2, o),
    )
)  # hand lifts tried for the one-corner path over the midpoint [m]
_LIFTS = np.array(LIFTS_M, dtype=float)  # the same, as an array for the compiled search
IK_PER_POSE = 6  # IK solutions kept per TCP pose (nearest to the start first)
WIDER_GOALS = 8  # with straight approaches (physics): where none of the nearest goals has one, 8x as many
SMOOTH_SHARE = 0.5  # at most this share of the time left after planning goes to smoothing
#: a safety net only: smoothing is bounded by its attempts (planners.smoothing), which
#: keeps same seed => same path; the deadline share still caps it
SMOOTH_MAX_S = 1.0
#: Execution (the simulator, and the final check here) uses half the planning padding:
#: a configuration between two states checked 1 deg apart may come a few millimetres
#: closer to an obstacle than either; the other half of the margin absorbs that.
EXECUTION_PADDING_SHARE = 0.5
VERIFY_ATTEMPTS = 3
NEAR_BOUND = 1.25  # PlanRequest.searches: no further search once the timed motion is within this of the straight line's bound
#: A start inside the robot's padding but clear of it at the execution padding (a robot whose
#: measured pose is a few millimetres off the planned one, as physics measures it) first moves
#: out of it: to the first state clear of the padding at these distances [rad], towards the
#: nearest goals, then in ESCAPE_DIRECTIONS seeded random directions
ESCAPE_RADII_RAD = (0.02, 0.05, 0.1, 0.2)
ESCAPE_DIRECTIONS = 32


class MotionPlanner:
    """Plans motions of a robot in a scene. One per process; keeps IK solvers."""

    def __init__(self, spec: RobotSpec, scene: Scene, dt: float = DEFAULT_DT) -> None:
        self.spec, self.scene, self.dt = spec, scene, dt
        self._ik = {side: IKSolver(spec, side) for side in spec.arms}
        self._dls_tables: dict[tuple[str, ...], tuple] = {}  # the compiled over-the-top search's arm chains
        self._kin = Kinematics(spec)
        self._checkers: dict[tuple, CollisionChecker] = {}

    # -- helpers ------------------------------------------------------------------------
    def _indices(self, groups: tuple[str, ...]) -> np.ndarray:
        for g in groups:
            if g not in self.spec.groups:
                raise InvalidRequestError(f"unknown group {g!r}; available: {', '.join(self.spec.groups)}")
        return np.concatenate([self.spec.indices(g) for g in groups])

    def _side_of(self, group: str) -> str:
        for side, arm in self.spec.arms.items():
            if arm.group == group:
                return side
        raise InvalidRequestError(f"group {group!r} is not an arm; arms: {', '.join(a.group for a in self.spec.arms.values())}")

    def checker(self, req: PlanRequest, groups: tuple[str, ...] | None = None, padding: float | None = None, strict: bool = False) -> CollisionChecker:
        """A collision model for this setting (wall, moving groups, left-out objects, padding;
        ``strict``: without the request's allowed contacts), built once per planner and pointed
        at each request's world (``retarget``): building one costs ~7 ms, as much as a whole
        short plan. Its check count starts at zero."""
        if strict:
            req = dataclasses.replace(req, allowed=())
        key = (req.wall, tuple(groups or req.groups), padding, strict)
        chk = self._checkers.get(key)
        if chk is None:
            chk = self._checkers[key] = CollisionChecker(
                self.spec, self.scene, req.state, wall=req.wall, moving=groups or req.groups, allowed=req.allowed, ignore=req.ignore,
                padding=padding,
            )  # fmt: skip
        else:
            chk.retarget(req.state, req.allowed, req.ignore)
        chk.n_checks = 0
        return chk

    def warm_up(self, collision: str = "coal") -> None:
        """Load every compiled kernel a plan uses (numba compiles once per machine, then loads
        from its cache on first use): the analytical IK, the local damped-least-squares IK of
        the over-the-top corners and, for ``collision="fast"``, the fast collision core."""
        from robots.ik import warm_up

        warm_up()
        q0 = self.spec.configuration(self.scene.start)
        side = next(iter(self._ik))
        tcp, base = self._ik[side].frames(q0)
        self._ik[side].local(q0, tcp, base)
        if collision == "fast":
            from robots.fastcollide import FastChecker

            fast = FastChecker(CollisionChecker(self.spec, self.scene, self.scene.initial_state({})))
            idx = np.arange(min(2, len(q0)))
            fast.is_free(q0)
            fast.edge_free(q0, idx, q0[idx], q0[idx] + 0.01, 0.005)
            fast.polyline_free(q0, idx, np.array([q0[idx], q0[idx] + 0.01]), 0.005)
            arm = self.spec.indices(self.spec.arm(side).group)
            self._lifts_compiled(fast, q0, arm, [side], {side: arm}, q0[arm], q0[arm], (0.5,), 1, 0.02)
            from planners import rrt_kernel  # the compiled search and smoother (numba: imported where used)

            a = q0[arm]
            rrt_kernel.search(fast, arm, q0, a, [a], self.spec.lower[arm], self.spec.upper[arm], 0.5, 0.02, 0, time.perf_counter())
            rrt_kernel.smoothed(fast, arm, q0, np.array([a, a, a]), self.spec.velocity[arm], 0.02, 0)

    # -- the request ------------------------------------------------------------------
    def plan(self, req: PlanRequest) -> PlanResult:
        t_start = time.perf_counter()
        deadline = t_start + req.deadline_s
        if req.deadline_s <= 0:
            raise InvalidRequestError(f"deadline must be positive, got {req.deadline_s} s")
        if req.planner not in PLANNERS:
            raise InvalidRequestError(f"unknown planner {req.planner!r}; available: {', '.join(PLANNERS)}")
        if req.timing not in TIMINGS:
            raise InvalidRequestError(f"unknown timing {req.timing!r}; available: {', '.join(TIMINGS)}")
        if req.resolution_rad <= 0:
            raise InvalidRequestError(f"resolution must be positive, got {req.resolution_rad} rad")
        if req.collision not in COLLISION_BACKENDS:
            raise InvalidRequestError(f"unknown collision back-end {req.collision!r}; available: {', '.join(COLLISION_BACKENDS)}")
        if req.search not in SEARCHES:
            raise InvalidRequestError(f"unknown search {req.search!r}; available: {', '.join(SEARCHES)}")
        if req.search == "compiled" and (req.planner, req.collision) != ("RRTConnect", "fast"):
            raise InvalidRequestError(f"the compiled search is RRT-Connect on the fast collision core: planner 'RRTConnect' and "
                                      f"collision 'fast', not {req.planner!r} and {req.collision!r}")  # fmt: skip
        idx = self._indices(req.groups)
        start_full = np.asarray(req.start, float)
        if start_full.shape != (self.spec.nq,):
            raise InvalidRequestError(f"start must have {self.spec.nq} joint values, got {start_full.shape}")
        timings = Timings()
        checker = self.checker(req)
        result = PlanResult(PlanStatus.FAILED, req.groups, timings=timings)
        q = start_full.copy()

        if req.collision == "fast":  # the compiled core: whole edges in one call (robots/fastcollide.py)
            checker = _fast(checker)

            def is_valid(x: np.ndarray) -> bool:
                q[idx] = x
                return checker.edge_free(q, idx, x, x, 0.0)  # a single state on the edges' own plan
        else:

            def is_valid(x: np.ndarray) -> bool:
                q[idx] = x
                return checker.is_free(q)

        segment_test = _segment_test(checker, q, idx, req.resolution_rad)
        known: dict[bytes, bool] = {}  # a request's segments asked again (the smoother's straight line, the verification)

        def segment_free(a: np.ndarray, b: np.ndarray) -> bool:
            key = a.tobytes() + b.tobytes()
            free = known.get(key)
            if free is None:
                free = known[key] = bool(segment_test(a, b))
            return free

        start = start_full[idx]
        if self.spec.limit_violations(start_full):
            return self._fail(
                result,
                PlanStatus.START_IN_COLLISION,
                "start outside the joint limits: " + "; ".join(self.spec.limit_violations(start_full)),
                checker,
            )
        escape = None  # the start inside the padding, not in contact: its first segment moves out
        if not is_valid(start):
            q[idx] = start
            contacts = ", ".join(map(str, checker.contacts(q)[:4]))
            exec_free = self._execution_segment_free(req, idx)
            if not exec_free(start, start):
                return self._fail(result, PlanStatus.START_IN_COLLISION, "start in collision: " + contacts, checker)
            escape = (start, exec_free, contacts)

        t0 = time.perf_counter()
        goals, status, message = self._goal_set(req, idx, start_full, checker)
        timings.ik_s = time.perf_counter() - t0
        if status is not None:
            return self._fail(result, status, message, checker)
        if escape is not None:
            start = self._out_of_padding(req, idx, start, goals, is_valid, escape[1])
            if start is None:
                return self._fail(result, PlanStatus.START_IN_COLLISION, f"start within the robot's padding ({escape[2]}) and no state "
                                  f"within {ESCAPE_RADII_RAD[-1]:g} rad clear of it to move out to", checker)  # fmt: skip
            start_full = start_full.copy()
            start_full[idx] = start
        ends, search = None, None
        holding = [s for s in req.state.attachments if self.spec.arm(s).group in req.groups]
        if req.approach_m > 0 and (req.allowed or holding):  # touch what the hands do not hold only on straight pieces at the ends
            ends, search = self._approach_ends(req, idx, start_full, start, goals, segment_free, checker, holding)
            # the nearest goals all lack a straight piece, or one the next motion can leave: look wider
            if (not ends.goals or ends.stuck_after) and isinstance(req.goal, PoseGoal):
                t0 = time.perf_counter()
                wide, status, _ = self._goal_set(req, idx, start_full, checker, widen=WIDER_GOALS)
                timings.ik_s += time.perf_counter() - t0
                if status is None:
                    wide_ends, wide_search = self._approach_ends(req, idx, start_full, start, wide, segment_free, checker, holding)
                    if not ends.goals or (wide_ends.goals and not wide_ends.stuck_after):
                        goals, ends, search = wide, wide_ends, wide_search
            if ends.notes:  # an end without a free straight piece: a path that may touch all the way is no plan
                return self._fail(result, PlanStatus.FAILED, "; ".join(ends.notes), checker)
            if ends.stuck_after and not isinstance(req.goal, PoseGoal):  # the caller has other goals to try
                return self._fail(result, PlanStatus.FAILED, "the goal configuration's straight piece ends where the hand, opened once it lets go, "
                                  "touches an object: the next motion could not leave that way", checker)  # fmt: skip

        # Attempts: a path whose timed motion fails verification (a thin contact between
        # two checked states) is planned again with the next seed while time remains.
        problems: list[str] = []
        for attempt in range(VERIFY_ATTEMPTS):
            outcome = self._attempt(req, result, timings, goals, start, idx, is_valid, segment_free, deadline, checker, attempt, ends, search,
                                    escape)  # fmt: skip
            if isinstance(outcome, PlanResult):
                return outcome
            path, traj, problems = outcome
            if not problems:
                result.path, result.status, result.trajectory = path, PlanStatus.SOLVED, traj
                result.collision_checks = checker.n_checks
                if attempt:
                    result.message = f"solved on attempt {attempt + 1} (earlier paths failed verification)"
                if result.path_source not in ("straight line", "over the top"):
                    self._search_again(req, result, timings, goals, start, idx, is_valid, segment_free, deadline, checker, ends, search, escape)
                    result.collision_checks = checker.n_checks
                return result
            if time.perf_counter() >= deadline:
                break
        result.path = path
        return self._fail(result, PlanStatus.FAILED, "verification failed: " + "; ".join(problems), checker)

    def _attempt(self, req, result, timings, goals, start, idx, is_valid, segment_free, deadline, checker, attempt, ends=None, search=None,
                 escape=None):  # fmt: skip
        """One plan -> smooth -> time -> verify pass: (path, trajectory, problems) or a failed result.
        ``ends``, ``search``: the search runs between approach and departure poses with no
        allowed contacts (planners/approach.py), the straight pieces join it to start and goal.
        ``escape``: (the request's start, its segment test at the execution padding, -): the path
        planned from ``start`` (out of the padding) begins with the segment from there."""
        t0 = time.perf_counter()
        path = None
        motion_goals, motion_free = goals, segment_free
        compiled = req.search == "compiled" and ends is None  # search and smoothing in one compiled call each
        if compiled:
            from planners import rrt_kernel
        if ends is not None:
            start, goals = ends.start, ends.goals
            is_valid_search, segment_free = search
        else:
            is_valid_search = is_valid
        if attempt == 0:  # straight line first
            for k, g in enumerate(goals[:STRAIGHT_LINE_GOALS]):
                if segment_free(start, g):
                    path, result.goal_index, result.straight_line = np.array([start, g]), k, True
                    result.path_source = "straight line"
                    break
        if path is None and attempt == 0 and req.over_the_top and ends is None:  # then over the top: one corner, above the joint-space midpoint
            t1 = time.perf_counter()
            path, k = self._lifted_path(req, idx, start, goals, segment_free, deadline, checker if req.collision == "fast" else None)
            timings.lift_s += time.perf_counter() - t1
            t0 += time.perf_counter() - t1  # not the search's
            if path is not None:
                result.goal_index, result.straight_line, result.path_source = k, False, "over the top"
        if path is None:
            result.straight_line = False
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                timings.planning_s += time.perf_counter() - t0
                return self._fail(result, PlanStatus.TIMEOUT, f"deadline of {req.deadline_s:g} s reached before planning", checker)
            if compiled:
                found, _ = rrt_kernel.search(checker, idx, np.asarray(req.start, float), start, goals, self.spec.lower[idx], self.spec.upper[idx],
                                             RRT_CONNECT_RANGE_RAD, req.resolution_rad, req.seed + attempt, deadline)  # fmt: skip
                geo = GeometricResult(found is not None, found if found is not None else np.empty((0, len(idx))), 0.0,
                                      found is None, 0)  # fmt: skip
            else:
                geo = plan_geometric(
                    req.planner,
                    self.spec.lower[idx],
                    self.spec.upper[idx],
                    is_valid_search,
                    start,
                    goals,
                    resolution_rad=req.resolution_rad,
                    time_s=remaining,
                    seed=req.seed + attempt,
                    # a kept roadmap's edge validator would check another request's world: not with the fast core
                    roadmap_key=self._roadmap_key(req) if req.planner == "PRM" and req.collision == "coal" else None,
                    motion_free=segment_free if req.collision == "fast" else None,
                )
            if not geo.solved:
                timings.planning_s += time.perf_counter() - t0
                st = PlanStatus.TIMEOUT if geo.timed_out else PlanStatus.FAILED
                return self._fail(result, st, f"{req.planner} found no path within {remaining:.3g} s", checker)
            path = geo.path
            result.goal_index = int(np.argmin([np.linalg.norm(path[-1] - g) for g in goals]))
            result.path_source = req.planner + (" (compiled)" if compiled else "")
        timings.planning_s += time.perf_counter() - t0
        result.raw_waypoints = len(path)

        if req.smooth and len(path) > 2:
            t0 = time.perf_counter()
            if compiled:  # bounded by attempts
                path = rrt_kernel.smoothed(checker, idx, np.asarray(req.start, float), path, self.spec.velocity[idx], req.resolution_rad, req.seed + attempt)
            else:
                budget = min(SMOOTH_MAX_S, max(0.0, SMOOTH_SHARE * (deadline - t0)))
                path = smooth(path, segment_free, req.seed + attempt, budget, self.spec.velocity[idx])
            timings.smoothing_s += time.perf_counter() - t0
        if ends is not None:  # the straight departure and approach pieces, where they are
            k = result.goal_index
            path, result.goal_index = ends.join(path, motion_goals, k), ends.goal_of[k]
            result.straight_line = result.straight_line and len(path) == 2
        segment_free = motion_free
        if escape is not None:
            path = np.vstack([escape[0], path])
            result.straight_line = False

        t0 = time.perf_counter()
        names, limits = (
            tuple(self.spec.joint_names[i] for i in idx),
            (self.spec.velocity[idx], self.spec.acceleration[idx], self.spec.jerk[idx]),
        )
        if req.timing == "continuous":
            polyline = None
            if req.collision == "fast":  # a blend's samples and the states between them in one call
                q = np.asarray(req.start, float).copy()
                polyline = lambda P: checker.polyline_free(q, idx, P, req.resolution_rad) < 0  # noqa: E731
            traj, blend = time_continuous(path, names, *limits, self.dt, is_valid, req.resolution_rad, polyline_free=polyline)
            result.corners, result.corner_stops, result.max_deviation_rad = blend.corners, blend.stops, blend.max_deviation_rad
            tolerance = MAX_DEVIATION_RAD
        else:
            traj = time_parameterize(path, names, *limits, self.dt)
            result.corners = result.corner_stops = max(0, len(path) - 2)
            result.max_deviation_rad, tolerance = 0.0, 1e-6
        problems = limit_violations(traj, *limits)
        problems += self._verify_collisions(req, idx, path, traj, segment_free, tolerance, escape[1] if escape is not None else None)
        timings.timing_s += time.perf_counter() - t0
        return path, traj, problems

    def _search_again(self, req, result, timings, goals, start, idx, is_valid, segment_free, deadline, checker, ends, search, escape) -> None:
        """``PlanRequest.searches``: more searches, each with its own seed, smoothed, timed and
        verified as the first; ``result`` takes the shortest timed motion that ends where the first
        does (the same goal configuration: what comes after it starts there). No more once the best is
        within NEAR_BOUND of the straight line's rest-to-rest time from start to its end."""
        result.searches = 1
        bound = rest_to_rest_s(result.path[-1] - result.path[0], self.spec.velocity[idx], self.spec.acceleration[idx])
        for k in range(1, req.searches):
            if result.trajectory.duration <= NEAR_BOUND * bound or time.perf_counter() >= deadline:
                return
            trial = PlanResult(PlanStatus.FAILED, req.groups, timings=timings)
            outcome = self._attempt(req, trial, timings, goals, start, idx, is_valid, segment_free, deadline, checker,
                                    VERIFY_ATTEMPTS + k, ends, search, escape)  # fmt: skip
            if isinstance(outcome, PlanResult):  # no path before the deadline
                continue
            path, traj, problems = outcome
            result.searches += 1
            if problems or traj.duration >= result.trajectory.duration or np.max(np.abs(path[-1] - result.path[-1])) > 1e-9:
                continue  # (another goal configuration: the next motions would start elsewhere -- a shorter motion here, longer ones after it)
            for name in ("goal_index", "straight_line", "path_source", "raw_waypoints", "corners", "corner_stops", "max_deviation_rad"):
                setattr(result, name, getattr(trial, name))
            result.path, result.trajectory = path, traj

    def _approach_ends(self, req: PlanRequest, idx: np.ndarray, start_full: np.ndarray, start: np.ndarray, goals, segment_free, checker, holding):
        """The search's ends and its collision tests without the allowed contacts (planners/approach.py).
        A moving arm's empty hand that is not open opens on its way, after the departure (the
        physics simulator opens it there): the search and the approach see it open."""
        strict = self.checker(req, strict=True)
        q = start_full.copy()
        for side in self.spec.arms:
            if self.spec.arm(side).group in req.groups and side not in req.state.attachments:
                q[self.spec.indices(self.spec.arm(side).hand)] = self.spec.open_hand(side)
        q_open = q.copy()  # the allowed contacts with open hands: the approach piece
        approach_free = _segment_test(checker, q_open, idx, req.resolution_rad)  # ``checker``: the fast twin already where fast (plan())

        def clear(x) -> dict[str, float]:  # carried objects' heights above the supports under them
            q[idx] = x
            return approach.lowest_clearance(self._kin, self.scene, req.state, q, holding)

        others = approach.Others(self.scene, req.state) if holding else None

        def carried_clear(x) -> bool:  # carried objects CLEARANCE_M above the supports and from the other objects
            if not holding:
                return True
            if min(clear(x).values(), default=np.inf) < approach.CLEARANCE_M:
                return False
            return approach.object_clearance(self._kin, self.scene, req.state, q, holding, others) >= approach.CLEARANCE_M  # q holds x

        if req.collision == "fast":
            fs = _fast(strict)

            def free(x):
                return fs.edge_free(q, idx, x, x, 0.0)

            def strict_segment(a, b) -> bool:
                return bool(fs.edge_free(q, idx, a, b, req.resolution_rad)) and all(carried_clear(s) for s in segment_states(a, b, req.resolution_rad * 4))
        else:

            def free(x):
                q[idx] = x
                return strict.is_free(q)

            def strict_segment(a, b):
                return all(strict_valid(s) for s in segment_states(a, b, req.resolution_rad))

        def strict_valid(x) -> bool:  # a Python bool: OMPL's binding takes no numpy one
            return bool(free(x) and carried_clear(x))

        near = {}  # side -> the objects its hand may touch (the allowed contacts), their positions
        for obj, side in req.allowed:
            if obj in req.state.objects and self.spec.arm(side).group in req.groups and obj not in {a.object for a in req.state.attachments.values()}:
                near.setdefault(side, []).append(np.array(req.state.objects[obj].position))

        def touching_sides(x):
            """The arms whose hands touch an object at ``x``, whose carried object rests on a
            support, or whose TCP is within NEAR_M of an object it may touch (a grab's goal, a
            place's start: they get their straight piece even where the open hand is free)."""
            q[idx] = x
            # the fast core free: no contact to list (it is never free where coal collides, tested)
            contacts = [] if req.collision == "fast" and free(x) else strict.contacts(q)
            sides = {strict.arm_of(c.a) or strict.arm_of(c.b) for c in contacts}
            sides |= {s for s, h in clear(x).items() if h < approach.RESTING_M}
            for side, points in near.items():
                tcp = self._kin.tcp_pose(q, side).translation
                if min(float(np.linalg.norm(tcp - p)) for p in points) < approach.NEAR_M:
                    sides.add(side)
            return sorted(s for s in sides if s is not None)

        def ik(side, q_full, target):
            return list(self._ik[side].solve(q_full, target, max_solutions=4, coarse=True).solutions)

        e = approach.ends(self.spec, self._kin, q.copy(), idx, start, list(goals), strict_valid, touching_sides, segment_free, approach_free,
                          req.approach_m, ik, self._after_release(req, q, idx, holding))  # fmt: skip
        return e, (strict_valid, strict_segment)

    def _after_release(self, req: PlanRequest, q: np.ndarray, idx: np.ndarray, holding: list[str]):
        """For a motion that carries objects: whether the arms could stand at an approach pose
        (arm vector over ``idx``) with the carrying hands open and what they carry left out --
        where the next motion departs to after a place (planners/approach.py). None for a
        motion that carries nothing."""
        if not holding:
            return None
        state = req.state.copy()
        held = tuple(state.attachments.pop(s).object for s in holding)
        chk = self.checker(dataclasses.replace(req, state=state, ignore=tuple(req.ignore) + held), strict=True)
        fast = _fast(chk) if req.collision == "fast" else None
        x = q.copy()
        for s in holding:
            x[self.spec.indices(self.spec.arm(s).hand)] = self.spec.open_hand(s)

        def leaves(a: np.ndarray) -> bool:
            x[idx] = a
            return bool(fast.edge_free(x, idx, a, a, 0.0)) if fast is not None else chk.is_free(x)

        return leaves

    def _lifted_path(self, req: PlanRequest, idx: np.ndarray, start: np.ndarray, goals, segment_free, deadline: float, fast=None):
        """A path over the top, before any search: (path, goal index) or (None, -1).

        Pick and place between tables: the straight joint-space line dips the hand into the
        table or the cubes between. Tried in turn, for the nearest goals: one corner
        above the joint-space midpoint (start -> m -> goal), then an arch of two corners at a
        third and two thirds, every moving hand moved by each offset of ``LIFTS_M`` (through
        IK, the solution nearest the joint-space point). Of the first ``LIFTED_CANDIDATES``
        free paths of a kind the quickest to run is taken: a gentle corner or two run far
        faster than a search's path. At most ``OVER_THE_TOP_TRIES`` candidates in all (a
        bound by count, so the same request gives the same path on any machine), then the
        planner searches with what is left of the deadline. (A lift-over-lower path with two
        right-angle corners was slower to run than the search's: measured, left out.)

        ``fast``: the fast collision twin of ``segment_free``'s checker; the lifts of each goal
        are then tried in one compiled call (planners/lift_kernel.py), with the same result.
        """
        full = np.asarray(req.start, float).copy()
        sides = [self._side_of(g) for g in req.groups]
        limits = (self.spec.velocity[idx], self.spec.acceleration[idx], self.spec.jerk[idx])

        arm_idx = {side: self.spec.indices(self.spec.arm(side).group) for side in sides}
        frames: dict[tuple[str, bytes], tuple] = {}  # (side, joint-space point) -> (TCP pose, arm base pose)

        def lifted(q_arms: np.ndarray, offset) -> np.ndarray | None:
            q = full.copy()
            q[idx] = q_arms
            out = q.copy()
            for side in sides:
                key = (side, q_arms.tobytes())
                if key not in frames:  # the same point for every offset tried
                    frames[key] = self._ik[side].frames(q)
                tcp, base = frames[key]
                target = pin.SE3(tcp.rotation, tcp.translation + np.asarray(offset, float))
                best = self._ik[side].local(q, target, base)  # the posture kept: the solution from q itself
                if best is None:
                    return None
                out[arm_idx[side]] = best
            return out[idx]

        compiled = fast is not None and len({len(i) for i in arm_idx.values()}) == 1
        tries = 0
        for fractions in ((0.5,), (1 / 3, 2 / 3)):  # one corner; else an arch of two
            for k, g in enumerate(goals[:STRAIGHT_LINE_GOALS]):
                free: list[np.ndarray] = []
                if tries < OVER_THE_TOP_TRIES and time.perf_counter() < deadline:
                    if compiled:
                        used, free = self._lifts_compiled(
                            fast, full, idx, sides, arm_idx, start, g, fractions, OVER_THE_TOP_TRIES - tries, req.resolution_rad
                        )
                    else:
                        used, free = _lifts(lifted, segment_free, start, g, fractions, OVER_THE_TOP_TRIES - tries, deadline)
                    tries += used
                if free:  # the quickest to run of the first few
                    return min(free, key=lambda p: continuous_duration(p, *limits, self.dt)), k
        return None, -1

    def _lifts_compiled(
        self, fast, full, idx, sides, arm_idx, start, goal, fractions, tries_left, resolution
    ) -> tuple[int, list[np.ndarray]]:
        """``_lifted_path``'s loop over the lifts of one goal, compiled: (tries used, free paths)."""
        from planners.lift_kernel import lift_search

        pos = {int(j): c for c, j in enumerate(idx)}
        side_cols = np.array([[pos[int(j)] for j in arm_idx[side]] for side in sides], dtype=np.int64)
        nf = len(fractions)
        base_R, base_p = np.empty((len(sides), nf, 3, 3)), np.empty((len(sides), nf, 3))
        tcp_R, tcp_p = np.empty((len(sides), nf, 3, 3)), np.empty((len(sides), nf, 3))
        for f, fr in enumerate(fractions):
            q = full.copy()
            q[idx] = start + fr * (goal - start)
            for s, side in enumerate(sides):
                tcp, base = self._ik[side].frames(q)
                base_R[s, f], base_p[s, f], tcp_R[s, f], tcp_p[s, f] = base.rotation, base.translation, tcp.rotation, tcp.translation
        consts = self._dls_tables.get(tuple(sides))
        if consts is None:  # the arms' chains for the kernel, stacked once per set of arms
            dls = [self._ik[side].dls for side in sides]
            consts = self._dls_tables[tuple(sides)] = (
                *(np.array([getattr(d, a) for d in dls]) for a in ("joint_R", "joint_p", "axes", "tcp_R", "tcp_p", "lower", "upper")),
                dls[0].max_iter,
                dls[0].damping,
            )
        out = np.empty((LIFTED_CANDIDATES, nf + 2, len(idx)))
        PF, PN = fast._plan_for(idx)
        used, found = lift_search(
            np.ascontiguousarray(start, dtype=float), np.ascontiguousarray(goal, dtype=float), np.array(fractions, dtype=float),
            _LIFTS, tries_left, LIFTED_CANDIDATES, side_cols, base_R, base_p, tcp_R, tcp_p, *consts[:7], consts[7], 1e-9, consts[8],
            fast.ref._pin_q(full), float(resolution),
            fast.F, fast.N, fast.B, PF, PN, out,
        )  # fmt: skip
        return int(used), [out[i].copy() for i in range(found)]

    def _verify_collisions(
        self, req: PlanRequest, idx: np.ndarray, path: np.ndarray, traj: Trajectory, segment_free, tolerance: float, first_free=None
    ) -> list[str]:
        """The timed motion stays within ``tolerance`` of the checked path, and both are collision-free.
        ``first_free``: the first segment's test instead of ``segment_free`` (out of the padding)."""
        out = []
        dev = float(np.max(_distances_to_path(traj.positions, path), initial=0.0))
        if dev > tolerance * (1 + 1e-9):
            out.append(f"timed trajectory leaves the path by {dev:.2e} rad (at most {tolerance:.2e})")
        for k in range(len(path) - 1):
            if not (first_free if k == 0 and first_free is not None else segment_free)(path[k], path[k + 1]):
                out.append(f"path segment {k} collides at the resolution")
        execution = self.checker(req, padding=self.spec.padding_m * EXECUTION_PADDING_SHARE)
        q = np.asarray(req.start, float).copy()
        if req.collision == "fast":  # the samples as one polyline in one call (the simulator re-checks with coal)
            k = _fast(execution).polyline_free(q, idx, traj.positions, req.resolution_rad)
            t_bad = None if k < 0 else float(traj.times[k])
        else:

            def free(x):
                q[idx] = x
                return execution.is_free(q)

            t_bad = self.trajectory_collision(traj, free, req.resolution_rad)
        if t_bad is not None:
            out.append(f"timed trajectory collides at t = {t_bad:.3f} s")
        return out

    @staticmethod
    def trajectory_collision(traj: Trajectory, is_valid, resolution_rad: float) -> float | None:
        """Time of the first collision along the sampled trajectory, checked at the resolution."""
        P = traj.positions
        if not is_valid(P[0]):
            return 0.0
        for k in range(1, len(P)):
            for s in segment_states(P[k - 1], P[k], resolution_rad):
                if not is_valid(s):
                    return float(traj.times[k])
        return None

    def _execution_segment_free(self, req: PlanRequest, idx: np.ndarray):
        """A segment test (arm vectors a -> b, the rest of the robot at the request's start) at the
        execution padding: what the simulator checks a motion with."""
        execution = self.checker(req, padding=self.spec.padding_m * EXECUTION_PADDING_SHARE)
        return _segment_test(_fast(execution) if req.collision == "fast" else execution, np.asarray(req.start, float).copy(), idx, req.resolution_rad)

    def _out_of_padding(self, req: PlanRequest, idx: np.ndarray, start: np.ndarray, goals, is_valid, exec_free) -> np.ndarray | None:
        """The first state clear of the padding at ESCAPE_RADII_RAD from a start inside it (towards
        the nearest goals first, then in seeded random directions) whose segment from the start is
        free at the execution padding; None if there is none."""
        rng = np.random.default_rng(req.seed)
        directions = [g - start for g in goals[:STRAIGHT_LINE_GOALS]] + list(rng.normal(size=(ESCAPE_DIRECTIONS, len(idx))))
        directions = [d / n for d in directions if (n := float(np.linalg.norm(d))) > 1e-9]
        lower, upper = self.spec.lower[idx], self.spec.upper[idx]
        for r in ESCAPE_RADII_RAD:
            for d in directions:
                x = np.clip(start + r * d, lower, upper)
                if is_valid(x) and exec_free(start, x):
                    return x
        return None

    def _fail(self, result: PlanResult, status: PlanStatus, message: str, checker: CollisionChecker) -> PlanResult:
        result.status, result.message = status, message
        result.collision_checks = checker.n_checks
        return result

    def _roadmap_key(self, req: PlanRequest) -> tuple:
        h = hashlib.sha1(req.state.dumps().encode()).hexdigest()
        other = np.delete(req.start, self._indices(req.groups))
        return (req.groups, h, req.wall, req.allowed, req.ignore, req.resolution_rad, np.round(other, 9).tobytes())

    def _goal_set(self, req: PlanRequest, idx: np.ndarray, start_full: np.ndarray, checker: CollisionChecker, widen: int = 1):
        """(goal configurations nearest first, failure status or None, message); a pose goal's
        set ``widen`` times as large (more IK branches, further from the start)."""
        start = start_full[idx]
        if isinstance(req.goal, JointGoal):
            goals = [np.asarray(g, float) for g in req.goal.configurations]
            for g in goals:
                if g.shape != (len(idx),):
                    raise InvalidRequestError(f"goal configuration must have {len(idx)} values, got {g.shape}")
                full = start_full.copy()
                full[idx] = g
                bad = self.spec.limit_violations(full)
                if bad:
                    raise InvalidRequestError("goal outside the joint limits: " + "; ".join(bad))
            q = start_full.copy()
            free = []
            for g in goals:
                q[idx] = g
                if checker.is_free(q):
                    free.append(g)
            if not free:
                q[idx] = goals[0]
                return [], PlanStatus.GOAL_IN_COLLISION, "goal in collision: " + ", ".join(map(str, checker.contacts(q)[:4]))
            free.sort(key=lambda g: float(np.linalg.norm(g - start)))
            return free[:MAX_GOALS], None, ""
        if not isinstance(req.goal, PoseGoal):
            raise InvalidRequestError("goal must be a JointGoal or a PoseGoal")
        return self._pose_goals(req, idx, start_full, checker, widen)

    def _pose_goals(self, req: PlanRequest, idx, start_full, checker, widen: int = 1):
        per_group: list[list[np.ndarray]] = []
        any_ik = False
        for g in req.groups:
            side = self._side_of(g)
            if side not in req.goal.poses:
                raise InvalidRequestError(f"pose goal has no pose for the {side} arm (moving groups: {', '.join(req.groups)})")
            arm_checker = self.checker(req, (g,))
            if req.collision == "fast":
                arm_checker = _fast(arm_checker)
            # every pose on the self-motion's coarse grid first, checked nearest first; the refined
            # grids (up to 80x the cost) only for the poses that had none, and only if too few
            poses = req.goal.poses[side]
            sols, missed = self._ik[side].nearest(
                start_full, poses, collision_free=arm_checker.is_free, per_target=IK_PER_POSE, total=2 * IK_PER_POSE * widen
            )
            if len(sols) < 2 * IK_PER_POSE * widen:
                for pose in (poses[k] for k in missed):
                    res = self._ik[side].solve(start_full, pose.to_se3(), collision_free=arm_checker.is_free, max_solutions=IK_PER_POSE)
                    if res.found:
                        sols.extend(res.solutions)
                    elif not any_ik:
                        any_ik = self._ik[side].solve(start_full, pose.to_se3(), max_solutions=1).found
            any_ik = any_ik or bool(sols)
            if not sols:
                if not any_ik:
                    return [], PlanStatus.NO_IK, f"no IK solution for the {side} arm's target"
                return [], PlanStatus.GOAL_IN_COLLISION, f"every IK solution of the {side} arm's target collides"
            sols.sort(key=lambda s: float(np.linalg.norm(s - start_full[self.spec.indices(g)])))
            per_group.append(sols[: 2 * IK_PER_POSE * widen])
        start = start_full[idx]
        q = start_full.copy()
        # the combinations nearest the start first (itertools.product's order), checked until
        # MAX_GOALS are free
        arrays = [np.array(g) for g in per_group]
        picks = np.meshgrid(*(np.arange(len(a)) for a in arrays), indexing="ij")
        combos = np.concatenate([a[k.ravel()] for a, k in zip(arrays, picks, strict=True)], axis=1)
        goals = []
        for k in np.argsort(np.sqrt(np.sum((combos - start) ** 2, axis=1)), kind="stable"):
            q[idx] = combos[k]
            if len(per_group) == 1 or checker.is_free(q):
                goals.append(combos[k].copy())
                if len(goals) == MAX_GOALS * widen:
                    break
        if not goals:
            return [], PlanStatus.GOAL_IN_COLLISION, "the two arms' goal configurations collide with each other in every combination"
        return goals, None, ""


def _lifts(lifted, segment_free, start, goal, fractions, tries_left: int, deadline: float) -> tuple[int, list[np.ndarray]]:
    """The lifts of one goal in turn (``_lifted_path``): (tries used, the first free paths)."""
    tries, free = 0, []
    for offset in LIFTS_M:
        if tries >= tries_left or time.perf_counter() >= deadline:
            break
        tries += 1
        via = [lifted(start + f * (goal - start), offset) for f in fractions]
        if any(v is None for v in via):
            continue
        path = np.array([start, *via, goal])
        # the segment into the goal first: nearly every candidate that fails, fails there
        # (obstacles around the goal), and a free segment costs every state
        if all(segment_free(a, b) for a, b in reversed(list(itertools.pairwise(path)))):
            free.append(path)
            if len(free) == LIFTED_CANDIDATES:
                break
    return tries, free


def _segment_test(checker, q: np.ndarray, idx: np.ndarray, resolution: float):
    """``(a, b) -> bool``: every state of the segment a -> b (arm vectors over ``idx``, the rest of
    the robot from ``q``) free at the resolution -- one call of the fast core's edge kernel for
    its checker, else coal state by state."""
    if hasattr(checker, "edge_free"):
        return lambda a, b: bool(checker.edge_free(q, idx, a, b, resolution))

    def free(a, b) -> bool:
        for x in segment_states(a, b, resolution):
            q[idx] = x
            if not checker.is_free(q):
                return False
        return True

    return free


def _fast(checker: CollisionChecker):
    """The coal checker's fast twin (robots/fastcollide.py), kept with it and refreshed to its world."""
    from robots.fastcollide import FastChecker

    fast = getattr(checker, "fast_twin", None)
    if fast is None:
        fast = checker.fast_twin = FastChecker(checker)
    fast.refresh()
    fast.n_checks = 0
    return fast


def _distances_to_path(P: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Each point's distance from the polyline ``path`` (nearest segment), all points at once."""
    P = np.atleast_2d(P)
    if len(path) < 2:
        return np.linalg.norm(P - path[0], axis=1)
    return np.min([distances_to_segment(P, a, b) for a, b in itertools.pairwise(path)], axis=0)


def _distance_to_path(p: np.ndarray, path: np.ndarray) -> float:
    return float(_distances_to_path(p, path)[0])

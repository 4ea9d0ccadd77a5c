"""Planning requests and results: plain data in, plain data out.

``planners`` sees a :class:`PlanRequest` (moving groups, start, goal, world snapshot,
wall, resolution, deadline, planner, seed) and returns a :class:`PlanResult` with a
:class:`PlanStatus`. It never imports ``dsl`` or ``executor``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from planners.trajectory import Trajectory
from robots.world import Pose, WorldState

COLLISION_BACKENDS = ("coal", "fast")
SEARCHES = ("ompl", "compiled")
DEFAULT_RESOLUTION_RAD = math.radians(1.0)  # thesis 7.1: 1 deg of joint motion per check


class PlanStatus(enum.Enum):
    """Outcome of a planning request. Only SOLVED carries a trajectory."""

    SOLVED = "solved"
    NO_IK = "no IK"  #: no IK solution for a pose goal (or none collision-free)
    START_IN_COLLISION = "start in collision"
    GOAL_IN_COLLISION = "goal in collision"  #: every goal configuration collides
    TIMEOUT = "timeout"  #: no path found before the deadline
    FAILED = "failed"  #: the planner gave up, or the result failed verification

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class PoseGoal:
    """TCP target poses (world frame) per arm side; each side may list alternatives.

    ``allowed`` names (object, side) contacts that are expected at the goal, such as
    a hand closing around the object it grasps.
    """

    poses: dict[str, tuple[Pose, ...]]


@dataclass(frozen=True)
class JointGoal:
    """Goal configurations of the moving groups (each row: the groups' joints, in order)."""

    configurations: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class PlanRequest:
    """One motion to plan.

    Args:
        groups: moving joint groups, e.g. ("right_arm",) or ("left_arm", "right_arm").
        start: whole-robot joint vector [rad] (``RobotSpec.joint_names`` order).
        goal: a :class:`JointGoal` or a :class:`PoseGoal`.
        state: object poses and attachments (its joint values are ignored).
        wall: plan with the virtual wall in the world.
        allowed: (object, side) contacts that are not collisions.
        resolution_rad: largest joint-space step between collision checks [rad].
        deadline_s: time for IK, planning and smoothing together [s].
        planner: an OMPL planner name (see ``planners.ompl_backend.PLANNERS``).
        seed: random seed; the same request and seed give the same path.
        smooth: shortcut and reduce the path.
        ignore: objects to leave out of the world (e.g. the one being placed virtually).
        timing: "continuous" (corners blended, planners/blend.py) or "segments" (every
            straight piece from rest to rest, planners/timing.py).
        over_the_top: when the straight line collides, try a path of one or two corners above
            the joint-space middle before the planner (off: the planner itself, e.g. to test it).
        collision: "coal" (pinocchio + coal, the reference) or "fast" (the compiled core,
            robots/fastcollide.py: whole edges in one call, OMPL's motion validator); the
            planner checks its timed motion with the same back-end at the execution padding,
            and the simulator re-checks every executed motion with coal either way.
        approach_m: > 0: an allowed contact (a grab's object at the goal, a released one at the
            start) is kept to straight pieces of this length along the hand's approach axis at
            the ends; the search between them allows none (planners/approach.py).
        search: "ompl" (the planner through OMPL) or "compiled" (RRT-Connect and the smoother
            each in one compiled call beside the fast core's edge kernel, planners/rrt_kernel.py:
            with ``planner`` RRTConnect and ``collision`` fast; a request with approach pieces
            searches through OMPL).
        searches: where the path comes from the search (neither the straight line nor over the
            top), search this many times in all, each with its own seed, smoothed and timed, and
            keep the shortest timed motion to the first one's goal configuration -- unless the first is within ``NEAR_BOUND`` of the
            straight line's rest-to-rest time to its goal already. A search the deadline cuts
            short is left out.
    """

    groups: tuple[str, ...]
    start: np.ndarray
    goal: JointGoal | PoseGoal
    state: WorldState
    wall: bool = False
    allowed: tuple[tuple[str, str], ...] = ()
    resolution_rad: float = DEFAULT_RESOLUTION_RAD
    deadline_s: float = 2.0
    planner: str = "RRTConnect"
    seed: int = 0
    smooth: bool = True
    ignore: tuple[str, ...] = ()
    timing: str = "continuous"
    over_the_top: bool = True
    collision: str = "coal"
    approach_m: float = 0.0
    search: str = "ompl"
    searches: int = 1


@dataclass
class Timings:
    """Wall-clock time of each phase [s]."""

    ik_s: float = 0.0
    planning_s: float = 0.0  # the straight line and the search
    smoothing_s: float = 0.0
    timing_s: float = 0.0  # timing the path and verifying the timed motion
    lift_s: float = 0.0  # the over-the-top candidates, tried before any search

    @property
    def total_s(self) -> float:
        return self.plan_smooth_s + self.timing_s

    @property
    def plan_smooth_s(self) -> float:
        return self.ik_s + self.planning_s + self.lift_s + self.smoothing_s


@dataclass
class PlanResult:
    status: PlanStatus
    groups: tuple[str, ...]
    path: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))  #: waypoints (k x n) [rad]
    raw_waypoints: int = 0  #: waypoints before smoothing
    trajectory: Trajectory | None = None
    timings: Timings = field(default_factory=Timings)
    collision_checks: int = 0
    message: str = ""
    goal_index: int = -1  #: which goal configuration the path reached
    straight_line: bool = False  #: solved by the direct segment
    path_source: str = ""  #: "straight line", "over the top" (one or two corners above the middle) or the OMPL planner
    corners: int = 0  #: interior corners of the timed path
    corner_stops: int = 0  #: corners the arm stops at (all of them with segments timing)
    max_deviation_rad: float = 0.0  #: largest distance of the timed motion from the path
    searches: int = 0  #: searches run (PlanRequest.searches): 0 where the straight line or over the top solved it

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def path_length_rad(self) -> float:
        if len(self.path) < 2:
            return 0.0
        return float(np.sum(np.linalg.norm(np.diff(self.path, axis=0), axis=1)))

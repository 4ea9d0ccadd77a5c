"""Approach and depart: a hand touches an object only on a short straight piece along its axis.

A motion may be allowed to touch an object its hand does not hold -- the object a grab takes
(its goal has the fingers around it) or the one the hand just let go of (its start has them
there). Our collision model then ignores that pair along the *whole* path, which no robot
can afford: a hand that sweeps through a cube on its way pushes it (issue 21). With
``PlanRequest.approach_m`` > 0 the planner keeps the allowance to two short pieces:

* depart: from a start that touches such an object, the TCP backs off ``approach_m`` along
  its approach axis (TCP -z, orientation kept within 10 deg; where the joint limits do not
  allow it, straight up, also turning the hand; 1.5, 1, 0.7 or 0.4 times the distance), a
  straight joint-space piece (tried and left out: up at 45 deg to a side -- a hand's fingers
  then drag what they let go of);
* approach: to a goal that touches one, the mirror piece from the backed-off pose;

and plans between the backed-off configurations with no such allowance (so smoothing and
shortcuts cannot cut through the object either); where no free straight piece exists the
request fails (a path allowed to touch all the way would sweep through the object). A held object resting on a support -- just
grabbed at the start, set down at a place's goal -- is the same case: our model tolerates it
touching the table, so a path could drag it along; the object leaves and meets the support
on the straight pieces, and between them keeps ``CLEARANCE_M`` above every support and from
every other object (our model lets a carried object pass 2 mm into another: on a robot
whose grasp slipped by a millimetre or two that is a push). Where a backed-off pose is out of reach or
not free, ``Ends.notes`` says why and the planner fails the request.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin

from robots.ik import DLSSolver
from robots.kinematics import Kinematics
from robots.spec import RobotSpec

APPROACH_M = 0.05  # physics runs: 5 cm straight along the hand's axis at a grab's end and a release's start
CLEARANCE_M = 0.01  # a carried object between the straight pieces: this far above any support
NEAR_M = 0.15  # a hand this close to an object it may touch (its TCP to the object's origin) gets its straight piece
RESTING_M = 0.005  # ... and closer than this it rests on one (the pieces lift it off, set it down)
DLS_DAMPING = 1e-3
DLS_ITERATIONS = 40
TOLERANCE_M = 2e-3  # a departure need not be exact: the straight piece is checked
ROTATION_WEIGHT = 0.3  # the hand may turn a little on the way out (a wrist at its limit)
ROTATION_TOLERANCE_RAD = np.radians(10.0)
TURN_TOLERANCE_RAD = np.radians(30.0)  # last resort: straight up, the hand turning by up to this (a wrist at its limit)


@dataclass
class Ends:
    """The search's start and goals, and what joins them to the motion's own."""

    origin: np.ndarray  # the motion's start (arm vector)
    start: np.ndarray  # ... the search's: the origin, or the departure from it
    departed: bool
    goals: list[np.ndarray]  # arm vectors the search ends at (approach poses, or the goals)
    goal_of: list[int]  # each search goal's index in the motion's goals
    approached: list[bool]
    notes: list[str] = field(default_factory=list)
    #: every goal's straight piece ends where the hands, opened once they let go, touch
    #: something: the next motion could not leave the goal the same way
    stuck_after: bool = False

    def join(self, path: np.ndarray, goals: list[np.ndarray], k: int) -> np.ndarray:
        """The motion's path from the search's (ending at search goal ``k``)."""
        head = [np.array([self.origin])] if self.departed else []
        tail = [np.array([goals[self.goal_of[k]]])] if self.approached[k] else []
        return np.concatenate([*head, path, *tail])


def backed_off(kin: Kinematics, spec: RobotSpec, q: np.ndarray, side: str, distance: float, ik=None):
    """Candidates for ``q`` with the arm of ``side`` moved so that its TCP stands back from
    where it is, orientation kept: ``distance`` x each of BACK_OFF_SHARES, along the hand's
    approach axis (TCP -z) or straight up (also turning by up to 30 deg: a wrist at its
    limit), by damped least squares from ``q`` (a joint at its
    limit stays there, the others make up for it) and, with ``ik(side, q, target)`` (arm
    solutions nearest ``q`` first), the nearest IK solution within MAX_JUMP_RAD."""
    idx = spec.indices(spec.arm(side).group)
    T0 = kin.tcp_pose(q, side)
    for share in BACK_OFF_SHARES:
        for axis in ("tcp", "up", "up, turning"):
            x = _moved(kin, spec, q, side, share * distance, axis)
            if x is not None:
                yield x
        if ik is not None:
            target = T0 * pin.SE3(np.eye(3), np.array([0.0, 0.0, -share * distance]))
            for sol in ik(side, q, target)[:2]:
                if np.max(np.abs(sol - q[idx])) <= MAX_JUMP_RAD:
                    x = q.copy()
                    x[idx] = sol
                    yield x


BACK_OFF_SHARES = (1.5, 1.0, 0.7, 0.4)
MAX_JUMP_RAD = 0.5  # an IK solution further from the start is no straight piece


def _moved(kin: Kinematics, spec: RobotSpec, q: np.ndarray, side: str, distance: float, axis) -> np.ndarray | None:
    T0 = kin.tcp_pose(q, side)
    if isinstance(axis, np.ndarray):  # a direction: up and to a side, at 45 deg
        target = pin.SE3(T0.rotation, T0.translation + distance * axis / np.linalg.norm(axis))
    elif axis == "tcp":
        target = T0 * pin.SE3(np.eye(3), np.array([0.0, 0.0, -distance]))
    else:
        target = pin.SE3(T0.rotation, T0.translation + np.array([0.0, 0.0, distance]))
    turning = isinstance(axis, str) and axis == "up, turning"
    weight, tolerance = (0.02, TURN_TOLERANCE_RAD) if turning else (ROTATION_WEIGHT, ROTATION_TOLERANCE_RAD)
    # a joint at its limit stays there; the others make up for it
    sol = _solver(spec, side).move(q, target, weight=weight, tol_p=TOLERANCE_M, tol_r=tolerance, damping=DLS_DAMPING,
                                   max_iter=DLS_ITERATIONS, margin=1e-6)  # fmt: skip
    if sol is None:
        return None
    x = q.copy()
    x[spec.indices(spec.arm(side).group)] = sol
    return x


_SOLVERS: dict[tuple[int, str], DLSSolver] = {}


def _solver(spec: RobotSpec, side: str) -> DLSSolver:
    """The arm's damped-least-squares solver, built once per robot and arm."""
    solver = _SOLVERS.get((id(spec), side))
    if solver is None or solver.spec is not spec:
        solver = _SOLVERS[(id(spec), side)] = DLSSolver(spec, side)
    return solver


def ends(spec: RobotSpec, kin: Kinematics, full: np.ndarray, idx: np.ndarray, start: np.ndarray, goals: list[np.ndarray],
         strict_valid, touching_sides, depart_free, approach_free, distance: float, ik=None, leaves=None) -> Ends:  # fmt: skip
    """Where the search runs without the allowance. ``strict_valid(x)``: free with no
    allowance; ``touching_sides(x)``: the arms whose hands touch an object there;
    ``depart_free(a, b)``, ``approach_free(a, b)``: the straight pieces free with the
    allowance (the hands as they start, and as they arrive); ``ik``: see :func:`backed_off`.
    Goals whose piece ends at an ``a`` with ``leaves(a)`` false come only where no other does."""

    stuck: dict[str, int] = {}  # joint -> ends it held back (no straight piece at all, the joint at its limit)

    def off(x: np.ndarray, segment_free) -> np.ndarray | None:
        sides = touching_sides(x)
        if not sides and strict_valid(x):
            return x
        q = full.copy()
        q[idx] = x
        options: Iterable[np.ndarray] = [q]
        for n, side in enumerate(sides):  # each touching arm backs off (both, in a 14-DOF motion)
            # the candidates computed as they are asked for, in their order: of an arm before the
            # last only the first three are built on, of the last only those up to the first free one
            candidates = (y for o in list(options)[:3] for y in backed_off(kin, spec, o, side, distance, ik))
            if n < len(sides) - 1:
                options = list(itertools.islice(candidates, 3))
                empty = not options
            else:
                first = next(candidates, None)
                empty = first is None
                options = [] if empty else itertools.chain([first], candidates)
            if empty:
                for j in _at_limits(spec, q, side):
                    stuck[j] = stuck.get(j, 0) + 1
        return next((o[idx] for o in options if strict_valid(o[idx]) and segment_free(x, o[idx])), None)

    def why() -> str:
        if not stuck:
            return ""
        joints = ", ".join(f"{j} at {n}" for j, n in sorted(stuck.items(), key=lambda kv: -kv[1])[:3])
        return f": the hand cannot move straight back at all where a joint stands within {LIMIT_NEAR_DEG:.0f} deg of its limit ({joints})"

    out = Ends(start, start, False, [], [], [])
    s = off(start, depart_free)
    if s is None:
        out.notes.append(f"the start touches an object and no straight departure of up to {BACK_OFF_SHARES[0] * distance * 100:.1f} cm is free{why()}")
    elif s is not start:
        out.start, out.departed = s, True
    stuck.clear()
    unleavable: list[tuple[int, np.ndarray]] = []  # goals whose piece's end is not free with the hands open
    for k, g in enumerate(goals):  # (``leaves``): the motion after a place departs along the same piece
        a = off(g, approach_free)
        if a is None:
            continue
        if a is not g and leaves is not None and not leaves(a):
            unleavable.append((k, a))
            continue
        out.goals.append(a)
        out.goal_of.append(k)
        out.approached.append(a is not g)
    if not out.goals and unleavable:  # no other: a place may still end there
        out.stuck_after = True
        for k, a in unleavable:
            out.goals.append(a)
            out.goal_of.append(k)
            out.approached.append(True)
    if not out.goals:
        out.notes.append(f"no goal of {len(goals)} has a free straight approach of up to {BACK_OFF_SHARES[0] * distance * 100:.1f} cm{why()}")
    return out


LIMIT_NEAR_DEG = 3.0


def _at_limits(spec: RobotSpec, q: np.ndarray, side: str) -> list[str]:
    """The arm's joints within LIMIT_NEAR_DEG of a limit at ``q``."""
    idx = spec.indices(spec.arm(side).group)
    near = np.minimum(q[idx] - spec.lower[idx], spec.upper[idx] - q[idx]) < np.radians(LIMIT_NEAR_DEG)
    return [spec.joint_names[i] for i, n in zip(idx, near, strict=True) if n]


def _carried(kin: Kinematics, scene, state, q: np.ndarray, sides):
    """Each object the arms of ``sides`` carry: its type and the world pose of its geometry's centre."""
    for side in sides:
        att = state.attachments.get(side)
        if att is not None:
            t = scene.object(att.object).type
            yield side, t, kin.tcp_pose(q, side) * att.tcp_T_object.to_se3() * t.center_offset()


def _bounding_radius(t) -> float:
    """The radius of the smallest sphere about an object type's geometry centre that holds it."""
    return float(np.linalg.norm(t.size)) / 2 if t.shape == "box" else float(np.hypot(t.size[0], t.size[1] / 2))


def lowest_clearance(kin: Kinematics, scene, state, q: np.ndarray, sides) -> dict[str, float]:
    """Per arm of ``sides`` that holds an object: the height of the object's lowest point
    above the top of the support under it [m] (inf: none under it)."""
    out = {}
    for side, t, M in _carried(kin, scene, state, q, sides):
        R, c = M.rotation, M.translation
        if t.shape == "box":
            bottom = c[2] - float(np.abs(R[2]) @ (np.asarray(t.size) / 2))
        else:
            r, h = t.size
            bottom = c[2] - (abs(R[2, 2]) * h / 2 + r * np.sqrt(max(0.0, 1.0 - R[2, 2] ** 2)))
        tops = [o.top_z() for o in scene.supports if o.contains_xy(c[0], c[1])]
        out[side] = bottom - max(tops) if tops else np.inf
    return out


class Others:
    """The objects no hand carries in a world, for :func:`object_clearance`: each one's geometry,
    its centre's pose and bounding radius, computed once for the many states a motion checks."""

    def __init__(self, scene, state) -> None:
        carried = {a.object for a in state.attachments.values()}
        self.geometry, self.pose, centres, radii = [], [], [], []
        for name, pose in state.objects.items():
            if name in carried:
                continue
            u = scene.object(name).type
            N = pose.to_se3() * u.center_offset()
            self.geometry.append(u.geometry())
            self.pose.append(coal.Transform3s(N.rotation, N.translation))
            centres.append(N.translation)
            radii.append(_bounding_radius(u))
        self.centres, self.radii = np.array(centres).reshape(-1, 3), np.array(radii)


def object_clearance(kin: Kinematics, scene, state, q: np.ndarray, sides, others: Others | None = None) -> float:
    """The smallest distance between an object the arms of ``sides`` carry and any object
    not carried [m] (inf: none whose bounding sphere comes within CLEARANCE_M). ``others``:
    ``Others(scene, state)``, where the caller checks many states of one world."""
    best = np.inf
    others = others if others is not None else Others(scene, state)
    for _, t, M in _carried(kin, scene, state, q, sides):
        ra = _bounding_radius(t)
        near = np.flatnonzero(np.linalg.norm(others.centres - M.translation, axis=1) - ra - others.radii <= CLEARANCE_M)
        if not len(near):
            continue
        geometry, pose = t.geometry(), coal.Transform3s(M.rotation, M.translation)
        for k in near:
            d = coal.distance(geometry, pose, others.geometry[k], others.pose[k], coal.DistanceRequest(), coal.DistanceResult())
            best = min(best, float(d))
    return best

"""Two hands on one object (issue 12): the hand-over and the two-handed carry.

Such a step moves both arms in the shared band by construction, so it is never parallel:

* **hand-over** (``handover OBJECT from A to B [at (x, y, z)]``): a meeting pose for the
  object (given, else searched in front of the robot between the two arms), the giving
  arm's configuration that holds it there with its grasp, and a grasp of the receiving
  hand among the object type's grasps turned by each of the object's symmetries (a cube
  may be taken by any face) -- IK for both, collision-free with the object attached to
  both hands. One 14-DOF plan brings both arms there; the receiving hand closes, the
  giving hand lets go and backs off along its approach. The object's frame is relabelled by
  the symmetry the receiver used, so that its grasp reads as the type's own grasp and a
  later ``place`` puts the object down upright.
* **two-handed grab** (``grab_both``): one grasp per end of the object, a collision-free
  pair of IK solutions, one 14-DOF plan to them.
* **two-handed carry** (``place_both``): a closed chain. The motion is planned in the
  object's pose space -- up, across (turning about z), down, each piece timed from rest to
  rest by a one-dimensional Ruckig profile along it -- and both arms follow the object by
  IK at every control period, each from its configuration of the period before (one
  branch of solutions: smooth joints). Where the joints' velocity, acceleration or jerk
  limits would be exceeded, the object moves slower; where a lift height collides, the
  next (8, 15, 25 cm) is tried. Every sample keeps the hands' relative pose exactly (to
  the IK's 1e-9); the simulator measures it again at every sample of the executed motion.

Why not OMPL's constrained planning: the projection-based planners need the constraint
Jacobian in Python per state and were slower than the whole validation here; the IK
path is deterministic, exact on the constraint, and its object path is what a user asks
for (lift, carry, put down). It is not complete: an object path with no collision-free
lift among the three fails with the reason.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin
import ruckig

from dsl.graph import OpKind, Step
from executor.goals import target_pose
from executor.world import World, close_on
from planners.motion import EXECUTION_PADDING_SHARE, MotionPlanner
from planners.smoothing import segment_states
from planners.timing import DEFAULT_DT
from planners.trajectory import Trajectory
from planners.verify import limit_violations
from robots.collision import CollisionChecker
from robots.grasping import hand_grasps, tcp_T_object, two_hand_grasp_pairs
from robots.ik import IKSolver
from robots.kinematics import Kinematics
from robots.world import Attachment, Pose

#: where a hand-over meets when the script does not say: the object's centre this far in
#: front of the shoulders' midpoint [m] ...
MEET_REACH_M = (0.45, 0.35, 0.55)
#: ... and this far above the object's centre when the giving hand holds it now [m]
MEET_RISE_M = (0.20, 0.10, 0.30)
MEET_YAWS_DEG = (0.0, 90.0, -90.0, 45.0, -45.0, 180.0)
MEET_TILTS_DEG = (0.0, 90.0, -90.0)  # the object turned on its side: the giving hand then comes level
RECEIVER_GRASP_STEP_DEG = 45.0
BACK_OFF_M = 0.08  # the giving hand leaves along its approach axis (or away from the other hand)
CARRY_LIFTS_M = (0.08, 0.15, 0.25)
CARRY_LIMITS = (0.25, 0.5, 2.0)  # the object's speed [m/s], acceleration, jerk along its path
TURN_RADIUS_M = 0.3  # one radian of the object's turn counts as this many metres of its path
CARRY_SLOWDOWNS = (1.0, 0.6, 0.36, 0.2, 0.1)
CHAIN_TOLERANCE = (0.001, math.radians(0.5))  # the hands' relative pose: 1 mm and 0.5 deg
IK_PER_POSE = 3
#: a hand-over's first search (the planning padding between the hands) gives up once this many
#: meetings held by both hands all left the giver no way out: the close search follows. The dual
#: Panda's first search never found one (0 of 17-38 such meetings on each of 8 hand-overs, 1.9 s
#: each, 2026-12-22); Justin's finds one at its first or second
STUCK_BACK_OFFS = 8
FOLLOW_ITERATIONS = 12
FOLLOW_DAMPING = 1e-4
NULL_GAIN = 0.3  # self-motion away from the joints' limits [rad per metre of the object's path, per unit gradient]
NULL_RATE = 10.0  # ... at most [rad per metre]
GRAB_BOTH_IK = 8
GRAB_BOTH_LOOKAHEAD = 12  # pairs of grasps tried with the carry that follows
LIFT_PROBE_M = 0.02  # solutions per hand and grasp pair, the one with the most room kept
#: a close hand-over (the receiving hand's open fingers pass the giver's nearer than the planning
#: padding allows -- physics opens an empty hand): the receiving hand's last piece, straight along its axis [m] ...
CLOSE_REACH_M = 0.06
CLOSE_PINCH_DEG = 20.0  # ... squeezing the faces the giver's fingers leave free (see _receiver_grasps)
CLOSE_RESOLUTION_RAD = math.radians(0.1)  # ... and the two straight pieces checked this finely (~1 mm at the hand)
MAX_JUMP_RAD = 0.5  # an IK solution further from the grasp's is no straight piece


class CoupledError(Exception):
    """The step cannot be done: the reason, for validation's diagnostic and the run's report
    (``hint``: what to do about it, where the cause says more than the step's kind)."""

    def __init__(self, message: str, hint: str = "") -> None:
        super().__init__(message)
        self.hint = hint


@dataclass
class Coupled:
    """What a coupled step does, fixed before anything moves (the same for validation and the run)."""

    kind: str  # handover | grab_both | place_both
    obj: str
    reason: str
    goal: dict[str, np.ndarray] = field(default_factory=dict)  # arm configurations the free motion goes to
    giver: str | None = None
    receiver: str | None = None
    meet: Pose | None = None  # the object's pose at the hand-over, in its relabelled frame
    receiver_grasp: Pose | None = None  # the receiver's tcp_T_object in that frame
    back_off: np.ndarray | None = None  # the giving arm's configuration once it has let go
    carry: Trajectory | None = None  # place_both: both arms along the object's path
    chain_error: tuple[float, float] = (0.0, 0.0)  # largest relative-pose error along it [m, rad]
    lift_m: float = 0.0
    #: a close hand-over (the hands nearer than the planning padding allows): the receiving arm's
    #: configuration CLOSE_REACH_M before its grasp, where the 14-DOF plan ends; the last piece to
    #: the grasp and the giver's way out are then straight lines, not planned (None: a plan to the grasp)
    close: np.ndarray | None = None


def carry_target(steps, step: Step, scene, state) -> Pose | None:
    """Where the next ``place_both`` of a ``grab_both`` step's object puts it (None: no such step)."""
    obj = step.ops[0].object
    for later in steps[step.index + 1 :]:
        for o in later.ops:
            if o.object == obj and o.kind is OpKind.PLACE_BOTH:
                return target_pose(o, scene, state)
        if any(o.object == obj for o in later.ops):
            return None
    return None


def coupled_kind(step: Step) -> str:
    kinds = {o.kind for o in step.ops}
    if kinds == {OpKind.GIVE, OpKind.TAKE}:
        return "handover"
    return "grab_both" if kinds == {OpKind.GRAB_BOTH} else "place_both"


class CoupledPlanner:
    """Plans coupled steps for one robot and scene; the checkers are built once, retargeted per world."""

    def __init__(self, spec, scene, checkers, dt: float = DEFAULT_DT) -> None:
        self.spec, self.scene, self.checkers, self.dt = spec, scene, checkers, dt
        self.kin = Kinematics.shared(spec)
        self.ik = {s: IKSolver(spec, s) for s in spec.arms}
        self.arm_idx = {s: spec.indices(spec.arm(s).group) for s in spec.arms}
        self.limits = {s: (spec.lower[self.arm_idx[s]], spec.upper[self.arm_idx[s]]) for s in spec.arms}
        self.transfer_checkers = type(checkers)(spec, scene)  # the object in both hands: a second model
        # ... and the giver's way out, once it let go: a third (a cache hands out one checker per
        # setting, pointed at the last world asked for -- shared, a failed back-off left the
        # transfer's checker pointed at the back-off's world for the next receiver solution)
        self.back_off_checkers = type(checkers)(spec, scene)
        self.close_padding = spec.padding_m * EXECUTION_PADDING_SHARE  # a close meeting's: the simulator's
        self._ik_memo: dict = {}

    def plan(self, world: World, step: Step, then: Pose | None = None) -> Coupled:
        self._ik_memo = {}  # IK answers within one step's search (its poses and seeds, exactly)
        kind = coupled_kind(step)
        if kind == "handover":
            give = next(o for o in step.ops if o.kind is OpKind.GIVE)
            take = next(o for o in step.ops if o.kind is OpKind.TAKE)
            return self.handover(world, give.object, give.arm, take.arm, give.pose)
        if kind == "grab_both":
            return self.grab_both(world, step.ops[0].object, then)
        return self.place_both(world, step.ops[0].object, target_pose(step.ops[0], self.scene, world.state))

    # -- helpers ---------------------------------------------------------------------------
    def _checker(self, state, allowed, padding: float | None = None) -> CollisionChecker:
        """Goals of both arms: neither may still touch what it let go of last (predict.py's rule)."""
        return self.checkers.get(state, wall=False, moving=list(self.spec.arm_groups), allowed=tuple(allowed), padding=padding)

    def _solve(self, q: np.ndarray, side: str, T: pin.SE3, free=None) -> list[np.ndarray]:
        if free is not None:
            return list(self.ik[side].solve(q, T, collision_free=free, max_solutions=IK_PER_POSE).solutions)
        seen = q.copy()  # the other arm's joints do not move this arm's chain: the giver's two solutions ask the same
        for other, idx in self.arm_idx.items():
            if other != side:
                seen[idx] = 0.0
        key = (side, T.homogeneous.tobytes(), seen.tobytes())
        got = self._ik_memo.get(key)
        if got is None:
            got = self._ik_memo[key] = list(self.ik[side].solve(q, T, max_solutions=IK_PER_POSE).solutions)
        return got

    def _with(self, q: np.ndarray, side: str, arm_q: np.ndarray) -> np.ndarray:
        out = q.copy()
        out[self.arm_idx[side]] = arm_q
        return out

    # -- hand-over ---------------------------------------------------------------------------
    def _meeting_poses(self, world: World, obj: str, giver: str, at) -> list[pin.SE3]:
        """Candidate poses of the object's frame at the hand-over, nearest the preferred first."""
        otype = self.scene.object(obj).type
        centre = otype.center_offset()
        if at is not None:
            centres = [np.array(at[:3])]
        else:
            mounts = [self.kin.frame_pose(world.q, self.spec.arm(s).mount).translation for s in self.spec.arms]
            mid = np.mean(mounts, axis=0)
            now = (self.kin.tcp_pose(world.q, giver) * world.state.attachments[giver].tcp_T_object.to_se3() * centre).translation
            centres = [np.array([mid[0] + dx, mid[1], now[2] + dz]) for dz in MEET_RISE_M for dx in MEET_REACH_M]
        out = []
        for tilt, c in itertools.product(MEET_TILTS_DEG, centres):  # upright first, everywhere
            for yaw in MEET_YAWS_DEG:
                R = pin.utils.rotate("z", math.radians(yaw)) @ pin.utils.rotate("x", math.radians(tilt))
                out.append(pin.SE3(R, c) * centre.inverse())  # the frame whose geometry centre is at c
        return out

    def _inside(self, obj: str, centre) -> str | None:
        """The support or obstacle that ``obj`` (upright, its geometry centred at ``centre``) would overlap."""
        geometry = self.scene.object(obj).type.geometry()
        at = coal.Transform3s(np.eye(3), np.asarray(centre[:3], float))
        for ob in self.scene.obstacles:
            T = ob.pose.to_se3()
            if coal.collide(
                geometry, at, ob.geometry(), coal.Transform3s(T.rotation, T.translation), coal.CollisionRequest(), coal.CollisionResult()
            ):
                return ob.name
        return None

    def handover(self, world: World, obj: str, giver: str, receiver: str, at=None) -> Coupled:
        """A hand-over's meeting: first with both hands as far apart as the planning padding asks;
        where none exists, a close one (``_handover(close=True)``)."""
        inside = self._inside(obj, at) if at is not None else None
        if inside is not None:  # 20.8: said as it is, not as "out of reach"
            where = "({:.2f}, {:.2f}, {:.2f}) m".format(*at[:3])
            raise CoupledError(f"the meeting point {where} lies inside {inside}: {obj} would overlap it there",
                               f"choose a point in free space, {obj} clear of {inside}, or leave `at` out")  # fmt: skip
        self._ik_memo = {}  # (the close search below asks again much of what the first asked)
        found = self._handover(world, obj, giver, receiver, at, close=False)
        if isinstance(found, Coupled):
            return found
        close = self._handover(world, obj, giver, receiver, at, close=True)
        if isinstance(close, Coupled):
            return close
        raise self._no_handover(obj, giver, receiver, at, *found)

    def _handover(self, world: World, obj: str, giver: str, receiver: str, at, close: bool) -> Coupled | tuple[int, dict[str, int]]:
        """The first meeting that works (or how many poses were tried and how far each stage got).
        ``close``: the hands may meet nearer than the planning padding allows -- the transfer
        checked with the execution padding, the receiver's last piece a straight line from a pose
        free with the planning padding, every ~1 mm of it checked, the giver's way out the same."""
        spec, scene = self.spec, self.scene
        otype = scene.object(obj).type
        X_giver = world.state.attachments[giver].tcp_T_object.to_se3()  # giver TCP -> object
        grasps = hand_grasps(spec, otype, RECEIVER_GRASP_STEP_DEG)
        receiver_hand = world.fork()
        close_on(spec, receiver_hand, receiver, otype.shape)
        padding = self.close_padding if close else None
        snapshot = world.snapshot()  # the approach's end: the receiver's hand as it is now, touching the object
        approach = self._checker(snapshot, ((obj, receiver),), padding)
        reach = self._checker(snapshot, (), None) if close else None  # a close meeting: where the receiver's last piece starts
        counts = {"giver": 0, "receiver_ik": 0, "receiver_free": 0, "backs_off": 0}
        tried = 0
        for P in self._meeting_poses(world, obj, giver, at):
            tried += 1
            T_giver = P * X_giver.inverse()
            giver_sols = self._solve(world.q, giver, T_giver)
            if not giver_sols:
                continue
            counts["giver"] += 1
            for S, g, T_recv in self._receiver_grasps(world, P, T_giver, otype, grasps, receiver, close):
                P_new = P * S  # the same object, its frame turned onto another face
                for qg in giver_sols[:2]:
                    q = self._with(world.q, giver, qg)
                    recv_sols = self._solve(q, receiver, T_recv)
                    if not recv_sols:
                        continue
                    counts["receiver_ik"] += 1
                    # the moment of transfer: the object in both hands, the receiver's closed
                    state = world.state.copy()
                    state.objects[obj] = Pose.from_se3(P_new)
                    state.attachments[giver] = Attachment(obj, giver, tcp_T_object(T_giver, P_new))
                    state.attachments[receiver] = Attachment(obj, receiver, Pose.from_se3(g.inverse()))
                    free = [qr for qr in recv_sols if approach.is_free(self._with(q, receiver, qr))]
                    if not free:
                        continue
                    both = self.transfer_checkers.get(state, wall=False, moving=list(spec.arm_groups), allowed=(), padding=padding)
                    for qr in free:
                        q2 = self._with(q, receiver, qr)
                        if not close:  # closed to its grasp shape; a close meeting's as it arrives: it closes until it touches (transfer)
                            hand = spec.indices(spec.arm(receiver).hand)
                            q2[hand] = receiver_hand.q[hand]
                        if not both.is_free(q2):
                            continue
                        pre = self._close_reach(receiver, q, qr, T_recv, reach, approach) if close else None
                        if close and pre is None:
                            continue
                        counts["receiver_free"] += 1
                        back = self._back_off(world, state, obj, giver, q2, close)
                        if back is None:  # the giving hand could not leave: another grasp
                            if not close and counts["receiver_free"] >= STUCK_BACK_OFFS and not counts["backs_off"]:
                                return tried, counts  # the hands are too close for the planning padding anywhere: the close search
                            continue
                        counts["backs_off"] += 1
                        where = "({:.2f}, {:.2f}, {:.2f}) m".format(*(P_new * otype.center_offset()).translation)
                        reason = (
                            f"hand-over at {where}: the arms meet in the shared band, so one 14-DOF plan brings both there "
                            f"(never parallel); the {receiver} hand takes {obj}, the {giver} hand lets go and backs off"
                        )
                        if close:
                            reason += (f" (the hands meet closer than the planning padding allows: the {receiver} hand's last "
                                       f"{CLOSE_REACH_M * 100:.0f} cm and the {giver} hand's way out are straight, checked every millimetre)")  # fmt: skip
                        return Coupled("handover", obj, reason, {giver: qg, receiver: qr}, giver, receiver, Pose.from_se3(P_new),
                                       Pose.from_se3(g.inverse()), back, close=pre)  # fmt: skip
        return tried, counts

    def _close_reach(self, receiver: str, q: np.ndarray, qr: np.ndarray, T_recv: pin.SE3, full, near) -> np.ndarray | None:
        """A close hand-over's receiver pose CLOSE_REACH_M back along its approach axis (IK within
        MAX_JUMP_RAD of ``qr``), free for ``full`` (the planning padding, the giver holding the
        object at the meeting), and the straight joint-space piece from it to ``qr`` free for
        ``near`` (the execution padding, the receiver allowed to touch the object) at every ~1 mm
        (None: none)."""
        target = T_recv * pin.SE3(np.eye(3), np.array([0.0, 0.0, -CLOSE_REACH_M]))
        for pre in self._solve(self._with(q, receiver, qr), receiver, target):
            if np.max(np.abs(pre - qr)) > MAX_JUMP_RAD or not full.is_free(self._with(q, receiver, pre)):
                continue
            if all(near.is_free(self._with(q, receiver, x)) for x in segment_states(pre, qr, CLOSE_RESOLUTION_RAD)):
                return pre
        return None

    @staticmethod
    def _no_handover(obj: str, giver: str, receiver: str, at, tried: int, counts: dict[str, int]) -> CoupledError:
        """Why no meeting pose worked: the first stage no candidate passed (and what to do)."""
        where = "at ({:.2f}, {:.2f}, {:.2f}) m".format(*at[:3]) if at is not None else f"at any of {tried} poses in front of the robot"
        if counts["giver"] == 0:
            why = f"the {giver} arm cannot hold {obj} {where} with its grasp (no IK solution)"
        elif counts["receiver_ik"] == 0:
            why = f"the {receiver} hand reaches no grasp of {obj} {where} (no IK solution)"
        elif counts["receiver_free"] == 0:
            why = f"every way both hands can hold {obj} {where} collides ({counts['receiver_ik']} tried)"
        else:
            why = f"the {giver} hand cannot back off from {obj} {where} without touching the {receiver} hand ({counts['receiver_free']} tried)"
        hint = (
            "choose a meeting point nearer the robot, between the arms, or leave `at` out (bimanual then searches one)"
            if at is not None
            else f"bimanual searched {tried} meeting poses in front of the robot: put {obj} down for the other hand instead "
            f"(`place`, then `grab` with the {receiver} arm)"
        )
        return CoupledError(f"no hand-over pose: {why}", hint)

    def _receiver_grasps(self, world: World, P: pin.SE3, T_giver: pin.SE3, otype, grasps, receiver: str, close: bool = False):
        """The receiving hand's candidate grasps at object pose P: the type's grasps turned by each
        symmetry, each TCP pose once, and only those that come from the receiver's side and not
        from the giver's (approach axes at least 90 deg apart): the others could only collide
        or be out of reach, and IK is the expensive part. ``close``: only those that squeeze the
        faces the giver's fingers leave free (thumb-to-fingers axes, TCP x, within CLOSE_PINCH_DEG
        of square): hands that close until they touch, side by side on one face, block each other."""
        shoulder = self.kin.frame_pose(world.q, self.spec.arm(receiver).mount).translation
        centre = (P * otype.center_offset()).translation
        giver_axis, giver_pinch = T_giver.rotation[:, 2], T_giver.rotation[:, 0]
        seen, out = set(), []
        for S, g in itertools.product(otype.symmetries(), grasps):
            T = P * S * g
            axis = T.rotation[:, 2]  # the TCP's approach axis, pointing into the object
            if float(axis @ giver_axis) > 1e-6 or float(axis @ (centre - shoulder)) < 0.0:
                continue
            if close and abs(float(T.rotation[:, 0] @ giver_pinch)) > math.sin(math.radians(CLOSE_PINCH_DEG)):
                continue
            key = tuple(np.round(np.concatenate([T.translation, T.rotation.ravel()]), 6))
            if key not in seen:
                seen.add(key)
                out.append((S, g, T))
        return out

    def _back_off(self, world: World, state, obj: str, giver: str, q: np.ndarray, close: bool = False) -> np.ndarray | None:
        """The giving arm withdrawn once it has let go (None: no free way): back along its approach
        axis, else away from the other hand, else both at once; 8 cm, else 4 cm. The way is
        straight and short: its every state at the planning resolution must be free (fingers
        sliding along the object may touch it, not the other hand); ``close``: every ~1 mm with
        the execution padding, its end with the planning padding."""
        T = self.kin.tcp_pose(q, giver)
        receiver = next(s for s in self.spec.arms if s != giver)
        away = T.translation - self.kin.tcp_pose(q, receiver).translation
        away /= max(float(np.linalg.norm(away)), 1e-9)
        back = -T.rotation[:, 2]
        both = (back + away) / max(float(np.linalg.norm(back + away)), 1e-9)
        st = state.copy()
        st.attachments.pop(giver)
        chk = self.back_off_checkers.get(st, wall=False, moving=list(self.spec.arm_groups), allowed=((obj, giver),))
        way, resolution = chk, math.radians(1.0)
        if close:
            way = self.back_off_checkers.get(st, wall=False, moving=list(self.spec.arm_groups), allowed=((obj, giver),), padding=self.close_padding)
            resolution = CLOSE_RESOLUTION_RAD
        start = q[self.arm_idx[giver]]
        for d, direction in itertools.product((BACK_OFF_M, BACK_OFF_M / 2), (back, away, both)):
            target = pin.SE3(T.rotation, T.translation + d * direction)
            for sol in self._solve(q, giver, target, chk.is_free):
                if all(way.is_free(self._with(q, giver, x)) for x in segment_states(start, sol, resolution)):
                    return sol
        return None

    # -- two hands on a two-handed object ------------------------------------------------------
    def _end_for(self, world: World, pair) -> dict[str, Pose]:
        """Which hand takes which end: the left hand the end further to the left (+y)."""
        a, b = pair
        left, right = (a, b) if a.position[1] >= b.position[1] else (b, a)
        return {"left": left, "right": right}

    def grab_both(self, world: World, obj: str, then: Pose | None = None) -> Coupled:
        """A collision-free pair of grasps, one per end. ``then``: where the next ``place_both``
        puts the object -- the pair is chosen so that the closed-chain carry there succeeds
        (the branch of IK each arm starts on decides whether it can follow the object)."""
        spec = self.spec
        o = self.scene.object(obj)
        chk = self._checker(world.snapshot(), tuple((obj, s) for s in spec.arms))
        candidates, reached = self._grasp_pairs(world, obj)
        first = None
        tried = 0
        for _, _, ql, qr in candidates:
            q = self._with(self._with(world.q, "left", ql), "right", qr)
            if not chk.is_free(q):
                continue
            c = Coupled("grab_both", obj, f"both hands take {obj} (a {o.type.name}, one hand per end): one 14-DOF plan to the pair of grasps",
                        {"left": ql, "right": qr})  # fmt: skip
            if then is None:
                return c
            first = first or c
            held = world.fork()
            meet(spec, held, c)
            grasp_both(spec, self.scene, self.kin, held, c)
            try:
                self.place_both(held, obj, then)
            except CoupledError:
                tried += 1
                if tried >= GRAB_BOTH_LOOKAHEAD:
                    break
                continue
            c.reason += "; chosen so that the carry to its target that follows succeeds"
            return c
        if first is not None:
            return first  # no pair lets the carry succeed: the place_both step reports why
        missing = [s for s in spec.arms if reached[s] == 0]
        if missing:
            raise CoupledError(f"the {missing[0]} hand reaches no grasp of {obj} (no IK solution at its end)")
        raise CoupledError(f"every pair of grasps of {obj} collides")

    def _grasp_pairs(self, world: World, obj: str) -> tuple[list, dict[str, int]]:
        """Every pair of IK solutions of the object's two-hand grasp pairs, best first: the carry
        starts with a lift, so the pairs that can lift the object highest (their branch of IK
        meets no joint limit) first, then the ones furthest from the limits. Also how many grasp
        ends each hand reached."""
        spec = self.spec
        o = self.scene.object(obj)
        reached = {s: 0 for s in spec.arms}
        room: dict[tuple, tuple[float, float]] = {}
        candidates = []
        for pair in two_hand_grasp_pairs(o, world.state.objects[obj], spec.grasp_heights.get(o.type.name)):
            ends = self._end_for(world, pair)
            sols = {s: list(self.ik[s].solve(world.q, ends[s].to_se3(), max_solutions=GRAB_BOTH_IK).solutions) for s in spec.arms}
            for s in spec.arms:
                reached[s] += bool(sols[s])
            if not all(sols.values()):
                continue
            score = {}
            for s in spec.arms:
                score[s] = []
                for q in sols[s]:
                    key = (s, ends[s], q.tobytes())
                    if key not in room:
                        room[key] = (self._lift_room(world.q, s, q, ends[s].to_se3()), self._margin(s, q))
                    score[s].append(room[key])
            for (sl, ql), (sr, qr) in itertools.product(
                zip(score["left"], sols["left"], strict=True), zip(score["right"], sols["right"], strict=True)
            ):
                candidates.append(((min(sl[0], sr[0]), min(sl[1], sr[1])), len(candidates), ql, qr))
        candidates.sort(key=lambda c: (-c[0][0], -c[0][1], c[1]))
        return candidates, reached

    def _lift_room(self, q_full: np.ndarray, side: str, arm_q: np.ndarray, T0: pin.SE3) -> float:
        """How high [m] the hand can rise straight up from ``arm_q``, following by IK (up to the highest lift)."""
        q = self._with(q_full, side, arm_q)
        room = 0.0
        for k in range(1, round(max(CARRY_LIFTS_M) / LIFT_PROBE_M) + 1):
            sol = self._follow(q, side, pin.SE3(T0.rotation, T0.translation + np.array([0.0, 0.0, k * LIFT_PROBE_M])), LIFT_PROBE_M)
            if sol is None:
                break
            q[self.arm_idx[side]] = sol
            room = k * LIFT_PROBE_M
        return room

    def _margin(self, side: str, arm_q: np.ndarray) -> float:
        """The smallest distance of a joint from its limits, as a share of its range."""
        lo, hi = self.limits[side]
        return float(np.min(np.minimum(arm_q - lo, hi - arm_q) / (hi - lo)))

    def place_both(self, world: World, obj: str, target: Pose) -> Coupled:
        spec = self.spec
        state = world.state
        if tuple(sorted(a.side for a in state.attachments.values() if a.object == obj)) != tuple(sorted(spec.arms)):
            raise CoupledError(f"{obj} is not held by both hands")
        X = {s: state.attachments[s].tcp_T_object.to_se3().inverse() for s in spec.arms}  # object -> TCP
        P0 = self.kin.tcp_pose(world.q, "left") * X["left"].inverse()  # where the hands hold it now
        # the chain as the hands stand now (exact in our model; a measured world's two grasps
        # place the object a few mm apart, and following one of them would jerk the other arm)
        X = {s: P0.inverse() * self.kin.tcp_pose(world.q, s) for s in spec.arms}
        PT = target.to_se3()
        chk = self._checker(world.snapshot(), ())
        whys = []
        for lift in CARRY_LIFTS_M:
            up = pin.SE3(np.eye(3), np.array([0.0, 0.0, lift]))
            waypoints = [P0, up * P0, up * PT, PT]
            for slow in CARRY_SLOWDOWNS:
                traj, err, problem = self._track(world, waypoints, X, slow)
                if traj is None:
                    whys.append(f"lifted {lift * 100:.0f} cm, {problem}")
                    break
                bad = limit_violations(traj.times, traj.positions, traj.joint_names, *self._limits(traj))
                if bad:
                    if slow == CARRY_SLOWDOWNS[-1]:
                        whys.append(f"lifted {lift * 100:.0f} cm, even at {slow:.0%} speed: {bad[0]}")
                    continue
                hit = self._collides(world, chk, traj)
                if hit:
                    whys.append(f"lifted {lift * 100:.0f} cm, a collision at {hit}")
                    break
                x, y, z = target.position
                reason = (f"both hands carry {obj} (a closed chain): planned in its pose space -- lifted {lift * 100:.0f} cm, "
                          f"carried to ({x:.2f}, {y:.2f}, {z:.2f}) m, put down -- with IK for both arms at every sample")  # fmt: skip
                return Coupled("place_both", obj, reason, {s: traj.end[self._cols(traj, s)] for s in spec.arms},
                               carry=traj, chain_error=err, lift_m=lift)  # fmt: skip
        raise CoupledError(f"no closed-chain carry of {obj}: " + "; ".join(whys))

    def _cols(self, traj: Trajectory, side: str) -> np.ndarray:
        names = self.spec.group(self.spec.arm(side).group)
        return np.array([traj.joint_names.index(j) for j in names])

    def _limits(self, traj: Trajectory):
        idx = np.array([self.spec.joint_index(j) for j in traj.joint_names])
        return self.spec.velocity[idx], self.spec.acceleration[idx], self.spec.jerk[idx]

    def _track(self, world: World, waypoints, X, slow: float):
        """Both arms following the object along the waypoints: (trajectory, largest chain error, problem)."""
        spec, dt = self.spec, self.dt
        names = tuple(j for s in spec.arms for j in spec.group(spec.arm(s).group))
        q = world.q.copy()
        rows = [np.concatenate([q[self.arm_idx[s]] for s in spec.arms])]
        times = [0.0]
        worst = (0.0, 0.0)
        v, a, j = (lim * slow for lim in CARRY_LIMITS)
        for A, B in itertools.pairwise(waypoints):
            turn = pin.log3(A.rotation.T @ B.rotation)
            length = float(np.linalg.norm(B.translation - A.translation) + TURN_RADIUS_M * np.linalg.norm(turn))
            if length < 1e-9:
                continue
            profile = _profile(length, v, a, j)
            P_prev = A
            t0 = times[-1]
            ts = np.arange(1, math.floor(profile.duration / dt) + 1) * dt
            if profile.duration - (ts[-1] if len(ts) else 0.0) > 1e-9:
                ts = np.append(ts, profile.duration)
            for t in ts:
                u = min(1.0, profile.at_time(float(t))[0][0] / length)
                P = pin.SE3(A.rotation @ pin.exp3(u * turn), (1 - u) * A.translation + u * B.translation)
                step_m = float(
                    np.linalg.norm(P.translation - P_prev.translation)
                    + TURN_RADIUS_M * np.linalg.norm(pin.log3(P_prev.rotation.T @ P.rotation))
                )
                P_prev = P
                for s in spec.arms:
                    T = P * X[s]
                    sol = self._follow(q, s, T, step_m)
                    if sol is None:
                        x, y, z = P.translation
                        return None, worst, f"the {s} arm cannot follow {'' if u < 1 else 'to '}({x:.2f}, {y:.2f}, {z:.2f}) m (IK)"
                    q[self.arm_idx[s]] = sol
                worst = max(worst, self._chain_error(q, X), key=lambda e: e[0] / CHAIN_TOLERANCE[0] + e[1] / CHAIN_TOLERANCE[1])
                rows.append(np.concatenate([q[self.arm_idx[s]] for s in spec.arms]))
                times.append(t0 + float(t))
        P_ = np.array(rows)
        T_ = np.array(times)
        if len(T_) < 2:
            return Trajectory.hold(names, P_[0], dt), worst, None
        V = np.gradient(P_, T_, axis=0)
        V[0] = V[-1] = 0.0
        Acc = np.gradient(V, T_, axis=0)
        return Trajectory(names, T_, P_, V, Acc, dt), worst, None

    def _follow(self, q: np.ndarray, side: str, T: pin.SE3, step_m: float) -> np.ndarray | None:
        """The arm's TCP onto ``T`` from its configuration in ``q``: damped least squares, its
        redundancy moved away from the joints' limits in proportion to the path travelled
        (``NULL_GAIN`` per metre: the self-motion starts and stops with the object, smoothly).
        None where it does not converge to 1e-9 within the limits."""
        arm = self.spec.arm(side)
        idx, (lo, hi) = self.arm_idx[side], self.limits[side]
        span = hi - lo
        x = q.copy()
        n = len(idx)
        for it in range(FOLLOW_ITERATIONS):
            M = self.kin.tcp_pose(x, side)
            e = np.concatenate([T.translation - M.translation, M.rotation @ pin.log3(M.rotation.T @ T.rotation)])
            if np.max(np.abs(e)) < 1e-10 and it:
                return x[idx].copy()
            J = self.kin.frame_jacobian(x, arm.tcp, arm.group)
            Jp = J.T @ np.linalg.inv(J @ J.T + FOLLOW_DAMPING**2 * np.eye(6))
            dq = Jp @ e
            if it == 0 and step_m > 0:  # the self-motion once per sample, inside the null space of the TCP's task
                qa = x[idx]
                # the gradient of sum span^2 / (4 (hi - q)(q - lo)) (Zghal et al.): steep near a limit
                grad = span**2 * (2 * qa - hi - lo) / (4 * np.maximum((hi - qa) * (qa - lo), 1e-9) ** 2)
                g = float(np.linalg.norm(grad))
                if g > 1e-12:  # at most NULL_RATE rad per metre of the object's path, smoothly saturated
                    dq += (np.eye(n) - Jp @ J) @ (-grad / g * NULL_RATE * math.tanh(NULL_GAIN * g / NULL_RATE) * step_m)
            x[idx] = np.clip(x[idx] + dq, lo, hi)
        M = self.kin.tcp_pose(x, side)
        if np.linalg.norm(M.translation - T.translation) < 1e-9 and np.linalg.norm(pin.log3(M.rotation.T @ T.rotation)) < 1e-9:
            return x[idx].copy()
        return None

    def _chain_error(self, q: np.ndarray, X) -> tuple[float, float]:
        """How far apart the object is as each hand holds it [m, rad] (0 on an exact chain)."""
        a = self.kin.tcp_pose(q, "left") * X["left"].inverse()
        b = self.kin.tcp_pose(q, "right") * X["right"].inverse()
        return float(np.linalg.norm(a.translation - b.translation)), float(np.linalg.norm(pin.log3(a.rotation.T @ b.rotation)))

    def _collides(self, world: World, chk: CollisionChecker, traj: Trajectory, resolution: float = math.radians(1.0)) -> str | None:
        q = world.q.copy()
        cols = np.array([self.spec.joint_index(j) for j in traj.joint_names])

        def free(x: np.ndarray) -> bool:
            q[cols] = x
            return chk.is_free(q)

        t = MotionPlanner.trajectory_collision(traj, free, resolution)  # q then holds the colliding state
        return None if t is None else f"t = {t:.2f} s: " + ", ".join(map(str, chk.contacts(q)[:3]))


def _profile(length: float, v: float, a: float, j: float) -> ruckig.Trajectory:
    """Rest to rest along ``length`` (one dimension), jerk-limited."""
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [length]
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
    traj = ruckig.Trajectory(1)
    otg.calculate(inp, traj)
    return traj


# -- what the step does to the world ----------------------------------------------------------------
def meet(spec, world: World, c: Coupled) -> None:
    for side, q in c.goal.items():
        world.q[spec.indices(spec.arm(side).group)] = q
        world.released.pop(side, None)


def transfer(spec, scene, kin, world: World, c: Coupled) -> None:
    """The hand-over's moment: the receiver closes on the object, the giver lets go. Its fingers
    keep their shape (as after a place): opened fully they would reach into the receiver's. In a
    close meeting the receiver's hand closes only until it touches the object (as physics closes
    a hand), which its shape as it arrived stands for: its grasp shape could reach into the giver's."""
    assert c.giver and c.receiver and c.meet and c.receiver_grasp
    world.state.objects[c.obj] = c.meet
    world.state.attachments[c.receiver] = Attachment(c.obj, c.receiver, c.receiver_grasp)
    if c.close is None:
        close_on(spec, world, c.receiver, scene.object(c.obj).type.shape)
    world.state.attachments.pop(c.giver)
    world.released[c.giver] = c.obj


def back_off(spec, world: World, c: Coupled) -> None:
    if c.back_off is not None and c.giver:
        world.q[spec.indices(spec.arm(c.giver).group)] = c.back_off


def grasp_both(spec, scene, kin, world: World, c: Coupled) -> None:
    obj = world.state.objects[c.obj].to_se3()
    for side in spec.arms:
        world.state.attachments[side] = Attachment(c.obj, side, tcp_T_object(kin.tcp_pose(world.q, side), obj))
        close_on(spec, world, side, scene.object(c.obj).type.shape)


def release_both(spec, kin, world: World, c: Coupled) -> None:
    assert c.carry is not None
    for side in spec.arms:
        world.q[spec.indices(spec.arm(side).group)] = c.carry.end[[c.carry.joint_names.index(j) for j in spec.group(spec.arm(side).group)]]
    att = world.state.attachments["left"]
    world.state.objects[c.obj] = Pose.from_se3(kin.tcp_pose(world.q, "left") * att.tcp_T_object.to_se3())
    for side in spec.arms:
        world.state.attachments.pop(side)
        world.released[side] = c.obj


def apply(spec, scene, kin, world: World, c: Coupled) -> None:
    """Every effect of the step at once (validation follows the world this way)."""
    if c.kind == "handover":
        meet(spec, world, c)
        transfer(spec, scene, kin, world, c)
        back_off(spec, world, c)
    elif c.kind == "grab_both":
        meet(spec, world, c)
        grasp_both(spec, scene, kin, world, c)
    else:
        release_both(spec, kin, world, c)

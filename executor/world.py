"""The world the executor follows: joint vector, object poses, attachments -- and what an
operation does to it (grab attaches, place puts down and checks that the object rests on a
support and overlaps nothing, open/close set the hand). Validation (executor/predict.py)
follows a predicted copy, the runner the master; :meth:`World.fork` gives a copy to try
things on (plan-ahead, a sequential step's second arm).
"""

from __future__ import annotations

import coal
import numpy as np

from dsl.graph import Op, OpKind
from executor.goals import target_pose
from robots.grasping import tcp_T_object
from robots.kinematics import Kinematics
from robots.scene import PENETRATION_TOLERANCE_M, REST_TOLERANCE_M, Scene, object_placement
from robots.spec import HAND_CLOSED, HAND_OPEN, RobotSpec
from robots.world import Attachment, Pose, WorldState


class World:
    """The predicted (or simulated) world: joint vector, object poses, attachments."""

    def __init__(self, spec: RobotSpec, scene: Scene, q: np.ndarray) -> None:
        self.spec, self.scene = spec, scene
        self.q = spec.apply_couplings(q)
        self.state = scene.initial_state(dict(zip(spec.joint_names, self.q, strict=True)))
        #: the object each hand let go of last: the hand still touches it, so its next
        #: motion (leaving the object) may start in contact with it
        self.released: dict[str, str] = {}
        #: objects a hand touches besides the one it let go of, as physics measured the world
        #: (a finger within the padding of a neighbour): its next motion may start there too
        self.touching: dict[str, tuple[str, ...]] = {}

    def contact_allowances(self) -> tuple[tuple[str, str], ...]:
        released = tuple((obj, side) for side, obj in self.released.items())
        return released + tuple((obj, side) for side, objs in sorted(self.touching.items()) for obj in objs if (obj, side) not in released)

    def fork(self) -> World:
        """An independent copy: joints, objects, attachments and what each hand let go of."""
        other = World.__new__(World)
        other.spec, other.scene = self.spec, self.scene
        other.q, other.state, other.released = self.q.copy(), self.state.copy(), dict(self.released)
        other.touching = dict(self.touching)
        return other

    def snapshot(self) -> WorldState:
        s = self.state.copy()
        s.joints = dict(zip(self.spec.joint_names, map(float, self.q), strict=True))
        return s


def touch_at_start(world: World, checker=None) -> list[tuple[str, str]]:
    """The contacts of the robot in the world as it starts (robot link, object or obstacle).

    A start configuration may rest fingers on the cubes (the thesis' crossing_5_5 does): a
    hand that touches an object is noted as having let go of it, so that its first motion
    may leave the contact (and only leave it: its goal must be clear, as after a place).
    ``checker``: one for this world with the arms moving (validation's cache), else one is built.
    """
    from robots.collision import CollisionChecker  # coal: only where a world is checked

    spec = world.spec
    chk = checker or CollisionChecker(spec, world.scene, world.state, wall=False, allowed=world.contact_allowances())
    pairs = [(c.a, c.b) if not c.a.startswith(("object:", "obstacle:")) else (c.b, c.a) for c in chk.contacts(world.q)]
    for link, other in pairs:
        side = next((s for s in spec.arms if link in spec.arm(s).hand_links), None)
        if side is not None and other.startswith("object:") and side not in world.released:
            world.released[side] = other.removeprefix("object:")
    return pairs


def apply_op(spec: RobotSpec, scene: Scene, kin: Kinematics, world: World, op: Op, arm_q: np.ndarray | None) -> str | None:
    """Move the arm to arm_q and apply the operation's effect; an error message or None."""
    side = op.arm
    if arm_q is not None:
        world.q[spec.indices(spec.arm(side).group)] = arm_q
        world.released.pop(side, None)
        world.touching.pop(side, None)
    if op.kind is OpKind.GRAB:
        obj = scene.object(op.object)  # type: ignore[arg-type]
        world.state.attachments[side] = Attachment(
            obj.name, side, tcp_T_object(kin.tcp_pose(world.q, side), world.state.objects[obj.name].to_se3())
        )
        close_on(spec, world, side, obj.type.shape)
    elif op.kind is OpKind.PLACE:
        # the fingers keep their shape: opening them fully next to the cubes already
        # placed would touch them (a script says `open` where it wants that)
        return placed_problem(scene, world.state, _let_go(kin, world, side))
    elif op.kind is OpKind.OPEN:
        open_hand(spec, world, side)
        if side in world.state.attachments:  # 20.4: the hand lets go of what it holds, where it stands
            name = _let_go(kin, world, side)
            problem = placed_problem(scene, world.state, name)
            if problem:
                return f"{op.describe()} would drop {name}: {problem.removeprefix(name + ' ')}"
    elif op.kind is OpKind.CLOSE:
        close_on(spec, world, side, HAND_CLOSED)
    return None


def _let_go(kin: Kinematics, world: World, side: str) -> str:
    """The hand lets go of what it holds: the object stays where the hand has it. Its name."""
    att = world.state.attachments.pop(side)
    world.state.objects[att.object] = Pose.from_se3(kin.tcp_pose(world.q, side) * att.tcp_T_object.to_se3())
    world.released[side] = att.object
    return att.object


def hand_motions(spec: RobotSpec, before: np.ndarray, after: np.ndarray) -> list:
    """Each hand whose fingers moved between two joint vectors, as a timed motion of its finger
    joints (the URDF's names) under the profile's limits -- the URDF's velocities, the
    profile's accelerations and jerks -- so that an open or close takes the hand's real time
    (issue 20.15). The kinematic simulator itself sets a hand at once."""
    from planners.timing import time_parameterize  # ruckig: only where motions are kept

    out = []
    for arm in spec.arms.values():
        idx = spec.indices(arm.hand)
        if np.max(np.abs(after[idx] - before[idx]), initial=0.0) > 1e-9:
            names = tuple(spec.joint_names[i] for i in idx)
            out.append(
                time_parameterize(np.array([before[idx], after[idx]]), names, spec.velocity[idx], spec.acceleration[idx], spec.jerk[idx])
            )
    return out


def close_on(spec: RobotSpec, world: World, side: str, shape: str) -> None:
    """Close the hand of ``side`` to the grasp the profile gives this object shape, else fully."""
    hand = spec.arm(side).hand
    shapes = [spec.arm(side).hand_shape(shape), spec.arm(side).hand_shape(HAND_CLOSED)]
    name = next((n for n in shapes if n in spec.hand_configurations.get(hand, {})), None)
    if name is not None:
        world.q[spec.indices(hand)] = spec.hand_configuration(hand, name)


def open_hand(spec: RobotSpec, world: World, side: str) -> None:
    hand = spec.arm(side).hand
    name = spec.arm(side).hand_shape(HAND_OPEN)
    if name in spec.hand_configurations.get(hand, {}):
        world.q[spec.indices(hand)] = spec.hand_configuration(hand, name)


def placement_problem(scene: Scene, state: WorldState, op: Op) -> str | None:
    """What is wrong with where a place would put its object, before any IK (issue 10.9, 10.10).

    The point must lie on a support's top face (the named one, for ``place ... on SUPPORT``),
    the object's footprint inside it; the bottom must rest on that top, neither floating
    above nor sunk into it; and the object must overlap no other object standing there.
    """
    att = state.attachments.get(op.arm)
    if att is None or op.target is None:
        return None
    pose = target_pose(op, scene, state)
    if problem := resting_problem(scene, att.object, pose, op.target.support):
        return problem
    placed = dict(state.objects)
    placed[att.object] = pose
    held = {a.object for a in state.attachments.values()}
    return overlap_problem(scene, placed, att.object, skip=held)


def resting_problem(scene: Scene, name: str, pose: Pose, support: str | None = None) -> str | None:
    """Why object ``name`` could not stand at ``pose`` (``support``: on that one), its
    neighbours aside: off every support's top, hanging over an edge, sunk into it or floating
    above it; None where it rests."""
    obj = scene.object(name)
    x, y, z = pose.position
    where = f"({x:.2f}, {y:.2f})"
    # the footprint may not hang over the edge (a box's half side, a cylinder's radius)
    margin = min(obj.type.size[:2]) / 2 if obj.type.shape == "box" else obj.type.size[0]
    if support is not None:
        sup = next(s for s in scene.supports if s.name == support)
        if not sup.contains_xy(x, y):
            return f"{where} is off {sup.name}'s top"
        if not sup.contains_xy(x, y, margin):
            return f"{where} is too near the edge of {sup.name}'s top: {name} would hang over it"
    under = [s for s in scene.supports if s.contains_xy(x, y)]
    if not under:
        return f"{where} is on no support: nothing under it to stand on"
    below = [s for s in under if s.top_z() <= z + REST_TOLERANCE_M]
    if not below:
        s = min(under, key=lambda s: s.top_z())
        return f"{name} would sink {s.top_z() - z:.3f} m into {s.name} (its top is at z = {s.top_z():.3f} m)"
    sup = max(below, key=lambda s: s.top_z())
    if z - sup.top_z() > REST_TOLERANCE_M:
        return f"{name} would float {z - sup.top_z():.2f} m above {sup.name} (its top is at z = {sup.top_z():.3f} m)"
    if not sup.contains_xy(x, y, margin):
        return f"{where} is too near the edge of {sup.name}'s top: {name} would hang over it"
    return None


def overlap_problem(scene: Scene, poses: dict[str, Pose], name: str, skip=()) -> str | None:
    """What object ``name`` would overlap at its pose in ``poses`` (the first other object
    there, ``skip`` aside), said; None where it overlaps none."""
    obj = scene.object(name)
    req = coal.CollisionRequest()
    req.security_margin = -PENETRATION_TOLERANCE_M
    me = object_placement(obj.type, poses[name])
    for other, opose in poses.items():
        if other == name or other in skip:
            continue
        there = object_placement(scene.object(other).type, opose)
        res = coal.CollisionResult()
        if coal.collide(
            obj.type.geometry(),
            coal.Transform3s(me.rotation, me.translation),
            scene.object(other).type.geometry(),
            coal.Transform3s(there.rotation, there.translation),
            req,
            res,
        ):
            return f"{name} would overlap {other} at its target"
    return None


#: where validation parks an object whose grab failed: it went with the hand, nobody knows where
#: (out of every collision and overlap check until a later place puts it at its target)
AWAY = Pose.from_xyz_yaw(0.0, 0.0, -100.0, 0.0)


def assume_done(scene: Scene, world: World, op: Op) -> None:
    """The effect of an operation that failed validation, as if it had succeeded (issues 10.11, 20.7).

    A grab takes its object out of the world (it went with the hand); a place puts its object
    at its target and frees the hand -- also one that follows a grab that failed -- so that
    what follows is judged on its own and not as a consequence of the first error.
    """
    if op.kind is OpKind.GRAB and op.object is not None:
        world.state.objects[op.object] = AWAY
    elif op.kind is OpKind.PLACE and op.target is not None:
        att = world.state.attachments.pop(op.arm, None)
        name = att.object if att is not None else op.object
        if name is not None and (att is not None or world.state.objects.get(name) == AWAY):
            world.state.objects[name] = target_pose(op, scene, world.state)
            world.released[op.arm] = name


def placed_problem(scene: Scene, state: WorldState, name: str) -> str | None:
    """A placed object must rest on a support and overlap no other object."""
    pose = state.objects[name]
    if scene.support_under(pose) is None:
        x, y, z = pose.position
        return f"{name} would not rest on a support at ({x:.3f}, {y:.3f}, {z:.3f}) m"
    return overlap_problem(scene, state.objects, name, skip={o for o in state.objects if state.holder_of(o)})

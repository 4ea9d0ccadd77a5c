"""Collision checking of a world state: robot, scene, held objects, virtual wall.

One :class:`CollisionChecker` is built per world snapshot (object poses and
attachments are fixed inside it; only joint values change between checks). It is a
pinocchio ``GeometryModel`` holding the robot's padded primitives (capsules for the
arm links, boxes for hands and torso), every obstacle, every movable object (on the
universe, or on the holding arm's last joint when attached) and, optionally, the
virtual wall. Which pairs are checked:

* robot vs robot, minus parent/child links, links on one rigid body, the profile's
  disabled pairs and the bodies of one hand among themselves (A.1's adjacency);
* robot vs obstacles, free objects and the wall (the wall only against the arms and
  what they hold: it is a planning device between the arms, 5.1.1);
* a held object vs everything except the hand holding it (thesis 6.1.1) -- or both hands,
  for an object both hold (it moves with the first; the closed chain keeps the other on it);
* ``moving`` given: only pairs in which at least one body moves with those groups
  (per-group mode: what a moving arm can hit);
* ``allowed``: (object, side) pairs whose contact is expected, such as the hand
  closing on the object it is about to grasp.

Contacts between a movable object and anything are tolerated up to
``TOUCH_TOLERANCE_M`` so that an object resting on (or lifted off) a table is not a
collision. Back-end choice: see ``bimanual bench collision`` and the README.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from robots.kinematics import Kinematics
from robots.scene import Scene, object_placement
from robots.spec import RobotSpec
from robots.world import WorldState

log = logging.getLogger(__name__)

TOUCH_TOLERANCE_M = 0.002
BACKENDS = ("broadphase", "pairs")


@dataclass(frozen=True)
class Contact:
    """Two bodies in collision: robot link names, ``object:NAME``, ``obstacle:NAME`` or ``wall``."""

    a: str
    b: str

    def __str__(self) -> str:
        return f"{self.a} <-> {self.b}"


@dataclass(frozen=True)
class _Body:
    name: str  # report name
    kind: str  # "robot" | "object" | "obstacle" | "wall"
    link: str | None = None
    side: str | None = None  # for held objects: the holding side


def _below(model: pin.Model, joint: int, joints: set[int]) -> bool:
    """True when ``joint`` is one of ``joints`` or moves with one of them."""
    while joint > 0:
        if joint in joints:
            return True
        joint = model.parents[joint]
    return False


@dataclass(frozen=True)
class _RobotPart:
    """What every checker of one robot (at one padding) shares: built once."""

    spec: RobotSpec
    model: pin.GeometryModel  # the padded robot bodies only
    bodies: tuple[_Body, ...]
    self_pairs: np.ndarray  # (n, n) bool: robot pairs checked
    hand_mask: dict[str, np.ndarray]  # side -> which robot bodies belong to its hand
    on_arm: np.ndarray  # which robot bodies move with an arm


_ROBOT_PARTS: dict[tuple[int, float], _RobotPart] = {}


def _robot_part(spec: RobotSpec, pad: float) -> _RobotPart:
    key = (id(spec), pad)
    part = _ROBOT_PARTS.get(key)
    if part is not None and part.spec is spec:
        return part
    model = spec.model
    gm = pin.GeometryModel()
    bodies = []
    for go in spec.geometry.geometryObjects:
        link = model.frames[go.parentFrame].name
        g = go.geometry
        if isinstance(g, coal.Cylinder) and spec.cylinders_as_capsules:
            g = coal.Capsule(g.radius + pad, 2 * g.halfLength)
        elif isinstance(g, coal.Cylinder):
            g = coal.Cylinder(g.radius + pad, 2 * g.halfLength + 2 * pad)
        elif isinstance(g, coal.Box):
            g = coal.Box(*(2 * g.halfSide + 2 * pad))
        elif isinstance(g, coal.Sphere):
            g = coal.Sphere(g.radius + pad)
        gm.addGeometryObject(pin.GeometryObject(go.name, go.parentJoint, go.parentFrame, go.placement, g))
        bodies.append(_Body(link, "robot", link=link))
    hand_links = {side: set(a.hand_links) for side, a in spec.arms.items()}
    joints = [go.parentJoint for go in gm.geometryObjects]
    arm_joints = {model.getJointId(j) for a in spec.arms.values() for j in spec.group(a.group)}
    n = len(bodies)
    pairs = np.zeros((n, n), dtype=bool)
    for i in range(n):
        for j in range(i + 1, n):
            li, lj, ji, jj = bodies[i].link, bodies[j].link, joints[i], joints[j]
            if ji == jj or model.parents[ji] == jj or model.parents[jj] == ji:
                continue  # one rigid body, or parent and child (adjacent)
            if frozenset((li, lj)) in spec.disabled_pairs or any(li in hl and lj in hl for hl in hand_links.values()):
                continue
            pairs[i, j] = True
    part = _RobotPart(
        spec,
        gm,
        tuple(bodies),
        pairs,
        {side: np.array([b.link in links for b in bodies], dtype=bool) for side, links in hand_links.items()},
        np.array([_below(model, j, arm_joints) for j in joints], dtype=bool),
    )
    _ROBOT_PARTS[key] = part
    return part


class CollisionChecker:
    """Collision queries for one robot in one world snapshot.

    Args:
        spec: the robot.
        scene: static obstacles and object shapes.
        state: object poses and attachments (joint values are given per query).
        wall: include the virtual wall (default: the scene's setting).
        moving: groups whose motion is checked (None: the whole robot).
        allowed: (object, side) pairs whose contact is not a collision.
        ignore: objects left out of the model altogether.
        absent: arms (sides) left out of every pair, with what they hold: a goal judged where
            the other arm will no longer stand (a crossed swap in one two-arm step).
        padding: robot padding [m] (default: the profile's); execution checks use less
            than planning, so that the margin absorbs the discretisation of checks.
        backend: "broadphase" (dynamic AABB tree) or "pairs" (every active pair).
    """

    def __init__(
        self,
        spec: RobotSpec,
        scene: Scene,
        state: WorldState,
        *,
        wall: bool | None = None,
        moving: Iterable[str] | None = None,
        allowed: Iterable[tuple[str, str]] = (),
        ignore: Iterable[str] = (),
        absent: Iterable[str] = (),
        padding: float | None = None,
        backend: str = "broadphase",
    ) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown collision backend {backend!r}; available: {', '.join(BACKENDS)}")
        self.spec, self.scene, self.backend = spec, scene, backend
        self.model = spec.model
        # the thread's shared pinocchio Data of this robot: a query fills it and is done with it
        # (forward kinematics, then the geometry placements); one per checker cost ~1 ms
        self.data = Kinematics.shared(spec).data
        self.wall = scene.wall.enabled if wall is None else wall
        self.n_checks = 0
        self._to_pin = np.array([self.model.idx_qs[self.model.getJointId(j)] for j in spec.joint_names])
        self._identity = bool(np.array_equal(self._to_pin, np.arange(self.model.nq)))
        pad = spec.padding_m if padding is None else padding
        robot = self._robot = _robot_part(spec, pad)
        # The model holds every body a world of this scene can have; a world (object
        # poses, what each hand holds, allowed contacts) only sets placements and which
        # pairs are active (:meth:`retarget`), so one checker serves a whole script.
        gm = robot.model.copy()  # the robot's padded bodies, built once per robot and padding
        bodies: list[_Body] = list(robot.bodies)
        for ob in scene.obstacles:
            gm.addGeometryObject(pin.GeometryObject(f"obstacle:{ob.name}", 0, 0, ob.pose.to_se3(), ob.geometry()))
            bodies.append(_Body(f"obstacle:{ob.name}", "obstacle"))
        self._objects: list[tuple[int, str]] = []  # (body index, object name); ignored ones only lose their pairs (retarget)
        for name, obj in scene.objects.items():
            self._objects.append((gm.addGeometryObject(pin.GeometryObject(f"object:{name}", 0, 0, pin.SE3.Identity(), obj.type.geometry())), name))
            bodies.append(_Body(f"object:{name}", "object"))
        if self.wall:
            gm.addGeometryObject(pin.GeometryObject("wall", 0, 0, scene.wall.pose(), scene.wall.geometry()))
            bodies.append(_Body("wall", "wall"))
        self.geometry_model = gm
        self.bodies = bodies

        n, n_robot = len(bodies), len(robot.bodies)
        self._moving_joints = self._joints_of(moving) if moving is not None else None
        kind = np.array([b.kind for b in bodies])
        self._is_object, self._is_wall = kind == "object", kind == "wall"
        robot_moves = np.array([self._moves(go.parentJoint, self._moving_joints) for go in robot.model.geometryObjects], dtype=bool)
        # Every pair some world can activate: robot pairs that can move, the robot and what
        # it may hold against the world; never the static world among itself.
        superset = np.zeros((n, n), dtype=bool)
        superset[:n_robot, :n_robot] = robot.self_pairs
        if self._moving_joints is not None:
            superset[:n_robot, :n_robot] &= robot_moves[:, None] | robot_moves[None, :]
        superset[:n_robot, n_robot:] = True
        superset[:, self._is_wall] &= np.concatenate([robot.on_arm, self._is_object[n_robot:]])[:, None]
        superset[np.ix_(self._is_object, self._is_object | (kind == "obstacle") | self._is_wall)] = True
        superset[np.ix_(kind == "obstacle", self._is_object)] = True
        superset = np.triu(superset, 1)
        gm.setCollisionPairs(superset)
        self._superset = superset
        self._pair_k = np.full((n, n), -1)
        self._pair_k[superset] = np.arange(int(superset.sum()))  # row-major: the order of gm.collisionPairs
        self._robot_moves = robot_moves
        self._link_side: dict[str, str] = {}  # robot link -> the arm it moves with
        for side in spec.arms:
            arm = self._joints_of([spec.arm(side).group])
            for go, b in zip(robot.model.geometryObjects, robot.bodies, strict=True):
                if _below(self.model, go.parentJoint, arm):
                    self._link_side[b.name] = side
        self._absent = frozenset(absent)
        self._absent_robot = np.array([self._link_side.get(b.name) in self._absent for b in robot.bodies], dtype=bool)
        self.geometry_data = pin.GeometryData(gm)
        # contacts of a movable object are tolerated up to TOUCH_TOLERANCE_M
        margins = np.where(self._is_object[:, None] | self._is_object[None, :], -TOUCH_TOLERANCE_M, 0.0)
        self.geometry_data.setSecurityMargins(gm, margins, True, False)
        self._manager = None
        if backend == "broadphase":
            self._manager = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(self.model, gm, self.geometry_data)
        self.target: tuple | None = None
        self.target_state: WorldState | None = None
        self.retarget(state, allowed, ignore)

    def retarget(self, state: WorldState, allowed: Iterable[tuple[str, str]] = (), ignore: Iterable[str] = ()) -> None:
        """Check another world of the same scene: object poses, what the hands hold, allowed
        contacts, the objects left out (``ignore``: in no pair).

        Which pairs are checked (module docstring) is one upper-triangular matrix; the
        geometry and the broad phase are kept.
        """
        allowed, ignore = frozenset(allowed), frozenset(ignore)
        key = (frozenset(state.objects.items()), frozenset(state.attachments.items()), allowed, ignore)
        if key == self.target:
            return
        # only the allowed contacts changed (validation checks each arm's goal with its own):
        # the placements stand, only the pair matrix is recomputed
        placed = self.target is not None and self.target[:2] == key[:2]
        spec, gm, robot = self.spec, self.geometry_model, self._robot
        holders: dict[str, list[str]] = {}  # an object both hands hold (a tray, a hand-over) hangs on the first
        for side, a in sorted(state.attachments.items()):
            holders.setdefault(a.object, []).append(side)
        n, n_robot = len(self.bodies), len(robot.bodies)
        moves = np.zeros(n, dtype=bool)
        moves[:n_robot] = self._robot_moves
        on_arm = np.zeros(n, dtype=bool)
        on_arm[:n_robot] = robot.on_arm
        held = np.zeros(n, dtype=bool)
        active = np.zeros((n, n), dtype=bool)
        active[:n_robot, :] = True  # robot vs robot: the superset is the selection
        active[n_robot:, n_robot:] = True
        allowed_sides: dict[str, set[str]] = {}
        for o, side in allowed:
            allowed_sides.setdefault(o, set()).add(side)
        for j, name in self._objects:
            obj, hands, go = self.scene.objects[name], holders.get(name, []), gm.geometryObjects[j]
            side = hands[0] if hands else None
            if side is not None:
                if not placed:
                    tcp = self.model.frames[self.model.getFrameId(spec.arm(side).tcp)]
                    go.parentJoint, go.parentFrame = tcp.parentJoint, tcp.parentFrame
                    go.placement = tcp.placement * state.attachments[side].tcp_T_object.to_se3() * obj.type.center_offset()
                held[j] = on_arm[j] = True
                moves[j] = self._moves(go.parentJoint, self._moving_joints)
            elif not placed:
                go.parentJoint, go.parentFrame = 0, 0
                go.placement = object_placement(obj.type, state.objects.get(name, obj.pose))
            if not placed:
                self.bodies[j] = _Body(f"object:{name}", "object", side=side)
            for s in allowed_sides.get(name, set()) | set(hands):
                active[:n_robot, j] &= ~robot.hand_mask[s]  # a held object vs its hand (6.1.1); an allowed contact
        if self._moving_joints is not None:  # only pairs in which something moves
            active &= moves[:, None] | moves[None, :]
        static = ~held
        static[:n_robot] = False
        active &= ~(static[:, None] & static[None, :])  # static vs static never changes
        active[:, self._is_wall] &= on_arm[:, None]  # the wall is a device between the arms only
        if self._absent:  # an arm that will have left: neither it nor what it holds is there
            gone = np.zeros(n, dtype=bool)
            gone[:n_robot] = self._absent_robot
            for j, name in self._objects:
                gone[j] = bool(self._absent & set(holders.get(name, ())))
            active[gone, :] = False
            active[:, gone] = False
        if ignore:  # objects left out of this world
            out = np.zeros(n, dtype=bool)
            for j, name in self._objects:
                out[j] = name in ignore
            active[out, :] = False
            active[:, out] = False
        active &= self._superset
        self.geometry_data.setActiveCollisionPairs(gm, active, True)
        self.pairs = np.argwhere(active)  # (n_pairs, 2) body indices of the active pairs
        self._active_k = self._pair_k[active]
        self.target = key
        self.target_state = state

    # -- pair selection ---------------------------------------------------------------
    def _joints_of(self, groups: Iterable[str]) -> set[int]:
        return {self.model.getJointId(j) for g in groups for j in self.spec.group(g)}

    def _moves(self, joint: int, joints: set[int] | None) -> bool:
        return True if joints is None else _below(self.model, joint, joints)

    # -- queries ---------------------------------------------------------------------
    def _pin_q(self, q: np.ndarray) -> np.ndarray:
        if self._identity:  # URDF order == joint_names order: no copy on the hot path
            return q
        out = np.empty(self.model.nq)
        out[self._to_pin] = q
        return out

    def is_free(self, q: np.ndarray) -> bool:
        """True when the whole-robot joint vector q [rad] is collision-free."""
        self.n_checks += 1
        if self._manager is not None:
            return not pin.computeCollisions(self.model, self.data, self._manager, self._pin_q(q), True)
        return not pin.computeCollisions(self.model, self.data, self.geometry_model, self.geometry_data, self._pin_q(q), True)

    def contacts(self, q: np.ndarray) -> list[Contact]:
        """Every colliding pair at q (slower than :meth:`is_free`; for reports)."""
        pin.computeCollisions(self.model, self.data, self.geometry_model, self.geometry_data, self._pin_q(q), False)
        out = []
        for k, (i, j) in zip(self._active_k, self.pairs, strict=True):
            if self.geometry_data.collisionResults[int(k)].isCollision():
                out.append(Contact(self.bodies[i].name, self.bodies[j].name))
        return out

    def arm_of(self, body: str) -> str | None:
        """The arm (side) a reported body moves with: one of its links, or an object it holds."""
        if body.startswith("object:"):
            held = self.target_state.attachments if self.target_state is not None else {}
            return next((s for s, a in sorted(held.items()) if a.object == body.removeprefix("object:")), None)
        return self._link_side.get(body)

    @property
    def n_pairs(self) -> int:
        return len(self.pairs)

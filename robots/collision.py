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
* a held object vs everything except the hand holding it (thesis 6.1.1);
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

from robots.scene import Scene, object_placement
from robots.spec import RobotSpec
from robots.world import WorldState

log = logging.getLogger(__name__)

TOUCH_TOLERANCE_M = 0.002
BACKENDS = ("broadphase", "pairs")
_ROBOT_PAIRS: dict[tuple[int, int], list[tuple[int, int]]] = {}  # robot self-collision pairs per robot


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
        padding: float | None = None,
        backend: str = "broadphase",
    ) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown collision backend {backend!r}; available: {', '.join(BACKENDS)}")
        self.spec, self.scene, self.backend = spec, scene, backend
        self.model = spec.model
        self.data = self.model.createData()
        self.wall = scene.wall.enabled if wall is None else wall
        self.n_checks = 0
        self._to_pin = np.array([self.model.idx_qs[self.model.getJointId(j)] for j in spec.joint_names])
        self._identity = bool(np.array_equal(self._to_pin, np.arange(self.model.nq)))
        gm = pin.GeometryModel()
        bodies: list[_Body] = []
        pad = spec.padding_m if padding is None else padding
        link_of: dict[int, str] = {}
        for go in spec.geometry.geometryObjects:
            link = self.model.frames[go.parentFrame].name
            g = go.geometry
            if isinstance(g, coal.Cylinder) and spec.cylinders_as_capsules:
                g = coal.Capsule(g.radius + pad, 2 * g.halfLength)
            elif isinstance(g, coal.Cylinder):
                g = coal.Cylinder(g.radius + pad, 2 * g.halfLength + 2 * pad)
            elif isinstance(g, coal.Box):
                g = coal.Box(*(2 * g.halfSide + 2 * pad))
            elif isinstance(g, coal.Sphere):
                g = coal.Sphere(g.radius + pad)
            gid = gm.addGeometryObject(pin.GeometryObject(go.name, go.parentJoint, go.parentFrame, go.placement, g))
            link_of[gid] = link
            bodies.append(_Body(link, "robot", link=link))
        for ob in scene.obstacles:
            gm.addGeometryObject(pin.GeometryObject(f"obstacle:{ob.name}", 0, 0, ob.pose.to_se3(), ob.geometry()))
            bodies.append(_Body(f"obstacle:{ob.name}", "obstacle"))
        holder = {a.object: side for side, a in state.attachments.items()}
        ignored = set(ignore)
        for name, obj in scene.objects.items():
            if name in ignored:
                continue
            side = holder.get(name)
            if side is not None:
                tcp = self.model.frames[self.model.getFrameId(spec.arm(side).tcp)]
                placement = tcp.placement * state.attachments[side].tcp_T_object.to_se3() * obj.type.center_offset()
                gm.addGeometryObject(
                    pin.GeometryObject(
                        f"object:{name}",
                        tcp.parentJoint,
                        tcp.parentFrame if hasattr(tcp, "parentFrame") else 0,
                        placement,
                        obj.type.geometry(),
                    )
                )
            else:
                pose = state.objects.get(name, obj.pose)
                gm.addGeometryObject(pin.GeometryObject(f"object:{name}", 0, 0, object_placement(obj.type, pose), obj.type.geometry()))
            bodies.append(_Body(f"object:{name}", "object", side=side))
        if self.wall:
            gm.addGeometryObject(pin.GeometryObject("wall", 0, 0, scene.wall.pose(), scene.wall.geometry()))
            bodies.append(_Body("wall", "wall"))
        self.geometry_model = gm
        self.bodies = bodies

        moving_joints = self._joints_of(moving) if moving is not None else None
        arm_joints = self._joints_of(a.group for a in spec.arms.values())
        moves = [self._moves(gm.geometryObjects[i].parentJoint, moving_joints) for i in range(len(bodies))]
        on_arm = [self._moves(gm.geometryObjects[i].parentJoint, arm_joints) for i in range(len(bodies))]
        hand_links = {side: set(a.hand_links) for side, a in spec.arms.items()}
        allowed = {(o, s) for o, s in allowed}
        disabled = spec.disabled_pairs

        # Robot bodies come first, in the same order for every checker of a robot: their
        # self-collision pairs are computed once per robot and cached.
        n_robot = sum(1 for b in bodies if b.kind == "robot")
        joints = [gm.geometryObjects[i].parentJoint for i in range(len(bodies))]
        key = (id(spec), n_robot)
        if key not in _ROBOT_PAIRS:
            _ROBOT_PAIRS[key] = [
                (i, j)
                for i in range(n_robot)
                for j in range(i + 1, n_robot)
                if self._robot_pair_checked(joints[i], joints[j], bodies[i].link, bodies[j].link, hand_links, disabled)
            ]
        pairs = [(i, j) for i, j in _ROBOT_PAIRS[key] if moving_joints is None or moves[i] or moves[j]]
        allowed_links = {o: set().union(*(hand_links[s] for oo, s in allowed if oo == o)) for o, _ in allowed}
        for j in range(n_robot, len(bodies)):
            b = bodies[j]
            obj = b.name.split(":", 1)[1] if b.kind == "object" else None
            skip_links = set(hand_links[b.side]) if b.side else set()  # a held object vs its hand (6.1.1)
            skip_links |= allowed_links.get(obj, set())
            for i in range(n_robot):
                if moving_joints is not None and not (moves[i] or moves[j]):
                    continue
                if b.kind == "wall" and not on_arm[i]:
                    continue  # the wall is a device between the arms only
                if bodies[i].link in skip_links:
                    continue
                pairs.append((i, j))
            for k in range(n_robot, j):  # static vs static never changes; a held object vs the world does
                if (b.side or bodies[k].side) and (moving_joints is None or moves[k] or moves[j]):
                    if "wall" in (b.name, bodies[k].name) and not (on_arm[k] if b.name == "wall" else on_arm[j]):
                        continue
                    pairs.append((k, j))
        for i, j in pairs:
            gm.addCollisionPair(pin.CollisionPair(i, j))
        self.pairs = pairs
        self.geometry_data = pin.GeometryData(gm)
        for k, (i, j) in enumerate(pairs):
            req = self.geometry_data.collisionRequests[k]
            if bodies[i].kind == "object" or bodies[j].kind == "object":
                req.security_margin = -TOUCH_TOLERANCE_M
            req.num_max_contacts = 1
        self._manager = None
        if backend == "broadphase":
            self._manager = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(self.model, gm, self.geometry_data)

    # -- pair selection ---------------------------------------------------------------
    def _joints_of(self, groups: Iterable[str]) -> set[int]:
        return {self.model.getJointId(j) for g in groups for j in self.spec.group(g)}

    def _moves(self, joint: int, joints: set[int] | None) -> bool:
        if joints is None:
            return True
        while joint > 0:
            if joint in joints:
                return True
            joint = self.model.parents[joint]
        return False

    def _robot_pair_checked(self, ji: int, jj: int, li, lj, hand_links, disabled) -> bool:
        if ji == jj or self.model.parents[ji] == jj or self.model.parents[jj] == ji:
            return False  # one rigid body, or parent and child (adjacent)
        if frozenset((li, lj)) in disabled:
            return False
        return not any(li in hl and lj in hl for hl in hand_links.values())

    @staticmethod
    def _held_by_hand(obj: _Body, other: _Body, hand_links) -> bool:
        return obj.kind == "object" and obj.side is not None and other.kind == "robot" and other.link in hand_links[obj.side]

    @staticmethod
    def _allowed(obj: _Body, other: _Body, hand_links, allowed) -> bool:
        if obj.kind != "object" or other.kind != "robot":
            return False
        name = obj.name.split(":", 1)[1]
        return any(o == name and other.link in hand_links[s] for o, s in allowed)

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
        for k, (i, j) in enumerate(self.pairs):
            if self.geometry_data.collisionResults[k].isCollision():
                out.append(Contact(self.bodies[i].name, self.bodies[j].name))
        return out

    @property
    def n_pairs(self) -> int:
        return len(self.pairs)

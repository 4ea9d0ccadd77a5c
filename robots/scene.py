"""Scenes: static obstacles, supports, movable objects, target slots, the virtual wall.

Scene files are YAML (see ``tasks/scenes/``). Lengths are metres, angles degrees.
A pose is ``{x, y, z, yaw}`` (yaw optional) or ``{x, y, z, quaternion: [x, y, z, w]}``.
Obstacles are boxes (pose = box centre) or cylinders (pose = centre); a box with
``support: true`` offers its top face to objects. A movable object's pose is the
centre of its *bottom* face, so an object resting on the table has z = 0.766.

Loading checks everything and reports every problem with its key path: unknown
keys, missing fields, wrong types, NaN/inf, non-positive sizes, duplicate names,
objects interpenetrating at start, objects floating or sunk (not on a support).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from robots.checks import Checker, load_yaml
from robots.errors import InputFileError, Problem, UnknownNameError
from robots.spec import DEFAULT_ROBOT, robot_wall
from robots.world import Pose, WorldState

REST_TOLERANCE_M = 0.002  # an object's bottom within 2 mm of a support's top rests on it
PENETRATION_TOLERANCE_M = 0.001  # deeper contact between objects counts as interpenetration


@dataclass(frozen=True)
class Grasp:
    """A family of grasps: TCP pose in the object frame, turned about the object's z."""

    name: str
    tcp_in_object: Pose
    yaw_step_deg: float = 15.0
    yaw_range_deg: tuple[float, float] = (0.0, 360.0)
    #: extra tilts of the hand about the TCP's x axis [deg] (a tilted top grasp reaches
    #: further, as thesis A.2/A.3's cube grasps, tilted ~20 deg, do)
    tilts_deg: tuple[float, ...] = (0.0,)

    def poses(self, step_deg: float | None = None, height: float | None = None) -> list[pin.SE3]:
        """All TCP poses in the object frame, one every ``step_deg`` [deg] about z, per tilt.

        ``height``: the TCP's height above the object's bottom for this robot's hand (the
        profile's ``grasp_heights_m``), instead of the one that fits Justin's hand.
        """
        step = step_deg or self.yaw_step_deg
        lo, hi = self.yaw_range_deg
        n = max(1, round((hi - lo) / step))
        tcp = self.tcp_in_object.to_se3()
        if height is not None:
            tcp = pin.SE3(tcp.rotation, np.array([tcp.translation[0], tcp.translation[1], height]))
        out = []
        for tilt in self.tilts_deg:
            base = tcp * pin.SE3(pin.utils.rotate("x", math.radians(tilt)), np.zeros(3))
            for k in range(n):
                a = math.radians(lo + k * step)
                out.append(pin.SE3(pin.utils.rotate("z", a), np.zeros(3)) * base)
        return out


@dataclass(frozen=True)
class ObjectType:
    """Shape of a movable object: ``box`` (size x, y, z) or ``cylinder`` (radius, height)."""

    name: str
    shape: str
    size: tuple[float, ...]  # box: (x, y, z); cylinder: (radius, height) [m]
    grasps: tuple[Grasp, ...]
    #: 2: an object carried with both hands (a tray): ``grasps`` are then one family per
    #: end, the first for one hand and the second for the other
    hands: int = 1
    #: for physics (executor/physics.py): mass [kg] and sliding friction coefficient against
    #: a finger pad or a table (None: not given -- physics refuses the object, naming it)
    mass_kg: float | None = None
    friction: float | None = None
    #: a box that is open at the top (a tray): a base and four walls this thick [m]. Physics
    #: builds it so (a hand's fingers straddle a wall); planning keeps the solid box around
    #: it, which holds everything the tray does (a conservative bound).
    wall_m: float | None = None

    def symmetries(self) -> tuple[pin.SE3, ...]:
        """Rotations about the geometry's centre that map the object onto itself (object frame).

        A box turns by any signed permutation of its axes that keeps its sizes (a cube has
        24); a cylinder is kept upright (a glass is not turned over). A hand-over may take
        an object by another face; relabelling its frame by the symmetry keeps every later
        operation's grasps and placements as they are (``executor/coupled.py``).
        """
        c = np.array([0.0, 0.0, self.height / 2])
        out = []
        if self.shape == "box":
            for perm in itertools.permutations(range(3)):
                if any(abs(self.size[i] - self.size[p]) > 1e-9 for i, p in enumerate(perm)):
                    continue
                for signs in itertools.product((1.0, -1.0), repeat=3):
                    R = np.zeros((3, 3))
                    for i, p in enumerate(perm):
                        R[p, i] = signs[i]
                    if np.linalg.det(R) > 0:
                        out.append(pin.SE3(R, c - R @ c))
        else:
            out.append(pin.SE3.Identity())
        out.sort(key=lambda M: -float(np.trace(M.rotation)))  # the identity first, then the least turned
        return tuple(out)

    @property
    def height(self) -> float:
        return self.size[2] if self.shape == "box" else self.size[1]

    @property
    def footprint_radius(self) -> float:
        """Radius of the smallest circle around the footprint [m]."""
        return math.hypot(self.size[0], self.size[1]) / 2 if self.shape == "box" else self.size[0]

    def geometry(self, padding: float = 0.0) -> coal.CollisionGeometry:
        if self.shape == "box":
            return coal.Box(*(s + 2 * padding for s in self.size))
        return coal.Cylinder(self.size[0] + padding, self.size[1] + 2 * padding)

    def center_offset(self) -> pin.SE3:
        """Geometry centre relative to the object frame (bottom centre)."""
        return pin.SE3(np.eye(3), np.array([0.0, 0.0, self.height / 2]))


def _top_grasp(h: float, step: float, tilts: tuple[float, ...] = (0.0,)) -> Grasp:
    # Hand pointing down (TCP z = -z), thumb towards the object's +x.
    R = np.diag([1.0, -1.0, -1.0])
    return Grasp("top", Pose.from_se3(pin.SE3(R, np.array([0.0, 0.0, h]))), step, (0.0, 360.0), tilts)


def _end_grasps(half_length: float, h: float, tilts: tuple[float, ...]) -> tuple[Grasp, Grasp]:
    """A two-handed object's grasps: one hand over each end of its x axis, pointing down,
    the thumb inside the rim or (turned by 180 deg) outside it; tilted about the TCP's x axis (the line across the rim) for reach."""
    out = []
    for end in (1.0, -1.0):
        R = np.diag([1.0, -1.0, -1.0]) if end < 0 else np.diag([-1.0, 1.0, -1.0])  # thumb (TCP x) towards the centre
        tcp = Pose.from_se3(pin.SE3(R, np.array([end * half_length, 0.0, h])))
        out.append(Grasp(f"end{'+' if end > 0 else '-'}x", tcp, 180.0, (0.0, 360.0), tilts))  # the thumb inside or outside the rim
    return out[0], out[1]


def _side_grasp(h: float, step: float) -> Grasp:
    # Hand horizontal, pointing along the object's +x at its axis; thumb to +y.
    R = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return Grasp("side", Pose.from_se3(pin.SE3(R, np.array([0.0, 0.0, h]))), step)


# Object types with the thesis' dimensions (4.2, 4.3, 5.2.1). Grasp heights fit OUR
# hand (robots/justin/generate_urdf.py): the fingers reach 0.065 m past the TCP, so
# a top grasp at h keeps the padded fingertips h - 0.075 m above the support (the
# cube grasp sits where A.2/A.3 put it: wrist 0.39 m above the cube);
# side grasps hold the object at about 60 % of its height.
# Masses and friction for physics [EST]: the thesis gives neither. A 6 cm cube of beech
# (~700 kg/m^3) weighs 0.15 kg; a carafe of 1 l glass, empty, ~0.6 kg; a drinking glass
# 0.25 kg; a cardboard tea box 0.1 kg; a 40 x 30 cm plastic tray 0.8 kg. Friction 0.6 is
# wood or glass against rubber finger pads and a wooden table top (MuJoCo takes the larger
# coefficient of the two bodies in contact; finger pads are 1.0, robots/mjcf.py).
OBJECT_TYPES: dict[str, ObjectType] = {
    "cube": ObjectType(
        "cube", "box", (0.06, 0.06, 0.06), (_top_grasp(0.10, 15.0, (0.0, 25.0)),), mass_kg=0.15, friction=0.6
    ),  # edge 0.06 m [T 5.2.1]; h, tilt as A.2/A.3
    "carafe": ObjectType("carafe", "cylinder", (0.045, 0.21), (_side_grasp(0.12, 5.0),), mass_kg=0.6, friction=0.6),  # h 0.21, d 0.09 [T 4.2]
    "glass": ObjectType("glass", "cylinder", (0.0435, 0.16), (_side_grasp(0.09, 5.0),), mass_kg=0.25, friction=0.6),  # h 0.16, d 0.087 [T 4.3]
    "teabox": ObjectType("teabox", "cylinder", (0.045, 0.18), (_side_grasp(0.10, 5.0),), mass_kg=0.1, friction=0.6),  # h 0.18, d 0.09 [T 4.3]
    # Thesis 2.2's tray (issue 12 asked 0.40 x 0.30 x 0.03 m), carried with both hands: each
    # hand closes on the middle of a short wall, thumb inside, from above; the TCP 0.095 m above
    # the bottom keeps the padded fingertips 2 cm above the support it stands on. Its walls
    # are 5 cm high, 6 mm thick (physics builds them; issue 21): the straight fingers end 2.5 cm
    # above the table at the lowest grasp our padded model lets over it, and rise ~1 cm as they
    # curl -- they passed over a 3 cm wall.
    "tray": ObjectType(
        "tray", "box", (0.40, 0.30, 0.05), _end_grasps(0.20, 0.095, (0.0, 20.0, -20.0)), hands=2, mass_kg=0.8, friction=0.6, wall_m=0.006
    ),
}


@dataclass(frozen=True)
class Obstacle:
    """A static body: ``box`` (size x, y, z) or ``cylinder`` (radius, height); pose = centre."""

    name: str
    shape: str
    size: tuple[float, ...]
    pose: Pose
    support: bool = False

    def geometry(self) -> coal.CollisionGeometry:
        return coal.Box(*self.size) if self.shape == "box" else coal.Cylinder(*self.size)

    def top_z(self) -> float:
        return self.pose.position[2] + (self.size[2] if self.shape == "box" else self.size[1]) / 2

    def contains_xy(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) lies on the top face (shrunk by ``margin``) [m]."""
        local = self.pose.to_se3().actInv(np.array([x, y, self.pose.position[2]]))
        if self.shape == "box":
            return abs(local[0]) <= self.size[0] / 2 - margin and abs(local[1]) <= self.size[1] / 2 - margin
        return math.hypot(local[0], local[1]) <= self.size[0] - margin


@dataclass(frozen=True)
class MovableObject:
    name: str
    type: ObjectType
    pose: Pose  # bottom centre, world frame


@dataclass(frozen=True)
class Slot:
    """A named target pose for an object (bottom centre, world frame)."""

    name: str
    pose: Pose


@dataclass(frozen=True)
class VirtualWall:
    """Thin box on the robot's mid-plane that keeps independently planned arms apart (5.1.1)."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]  # x (depth), y (width), z (height) [m]
    enabled: bool = True

    def geometry(self) -> coal.Box:
        return coal.Box(*self.size)

    def pose(self) -> pin.SE3:
        return pin.SE3(np.eye(3), np.array(self.center))


# Thesis 5.2.1.1: 0.65 x 0.004 x 0.7 m (H x W x D), in the middle of the table.
DEFAULT_WALL = VirtualWall(center=(0.70, 0.0, 1.091), size=(0.70, 0.004, 0.65), enabled=False)


@dataclass(frozen=True)
class Scene:
    name: str
    file: str
    robot: str
    start: str
    description: str
    obstacles: tuple[Obstacle, ...]
    objects: MappingProxyType  # name -> MovableObject
    slots: MappingProxyType  # name -> Slot
    wall: VirtualWall
    notes: tuple[str, ...] = field(default=())

    def object(self, name: str) -> MovableObject:
        if name not in self.objects:
            raise UnknownNameError("object", name, self.objects)
        return self.objects[name]

    def slot(self, name: str) -> Slot:
        if name not in self.slots:
            raise UnknownNameError("slot", name, self.slots)
        return self.slots[name]

    def obstacle(self, name: str) -> Obstacle:
        for o in self.obstacles:
            if o.name == name:
                return o
        raise UnknownNameError("obstacle", name, [o.name for o in self.obstacles])

    @property
    def supports(self) -> tuple[Obstacle, ...]:
        return tuple(o for o in self.obstacles if o.support)

    def support_under(self, pose: Pose, footprint: float = 0.0) -> Obstacle | None:
        """The support an object with bottom centre ``pose`` rests on, if any."""
        x, y, z = pose.position
        for s in self.supports:
            if abs(s.top_z() - z) <= REST_TOLERANCE_M and s.contains_xy(x, y):
                return s
        return None

    def initial_state(self, joints: dict[str, float]) -> WorldState:
        return WorldState(joints=dict(joints), objects={n: o.pose for n, o in self.objects.items()})


MAX_BODIES = 10_000  # issue 10.16: obstacles + objects + slots of one scene


def load_scene(path: str | Path) -> Scene:
    """Load and check a scene file; every problem is reported (InputFileError)."""
    path = Path(path)
    raw = load_yaml(path)
    c = Checker(str(path))
    top = c.mapping(
        raw,
        "",
        required=("name", "obstacles"),
        optional=("description", "robot", "start", "objects", "slots", "wall", "object_types", "notes"),
    )
    c.raise_if_any()
    assert top is not None
    count = sum(len(top.get(k) or ()) for k in ("obstacles", "objects", "slots") if isinstance(top.get(k), list))
    if count > MAX_BODIES:
        raise InputFileError(
            [Problem(str(path), "", f"{count:,} obstacles, objects and slots: more than {MAX_BODIES:,}, the limit of one scene")]
        )
    names: dict[str, str] = {}

    def claim(name: Any, where: str) -> str | None:
        n = c.string(name, f"{where}.name")
        if n is None:
            return None
        if n in names:
            c.error(f"{where}.name", f"duplicate name {n!r} (first used at {names[n]})")
            return None
        names[n] = where
        return n

    types = dict(OBJECT_TYPES)
    for tname, t in (c.mapping(top.get("object_types") or {}, "object_types") or {}).items():
        ot = _object_type(c, f"object_types.{tname}", str(tname), t)
        if ot:
            types[str(tname)] = ot

    obstacles = []
    for k, o in enumerate(_as_list(c, top.get("obstacles"), "obstacles")):
        where = f"obstacles[{k}]"
        o = c.mapping(o, where, required=("name", "pose"), optional=("box", "cylinder", "support"))
        if o is None:
            continue
        name = claim(o.get("name"), where)
        pose = _pose(c, o.get("pose"), f"{where}.pose") if "pose" in o else None
        shape, size = _shape(c, o, where)
        support = c.boolean(o.get("support", False), f"{where}.support")
        if name and pose and shape:
            obstacles.append(Obstacle(name, shape, size, pose, bool(support)))

    objects: dict[str, MovableObject] = {}
    for k, o in enumerate(_as_list(c, top.get("objects", []), "objects")):
        where = f"objects[{k}]"
        o = c.mapping(o, where, required=("name", "type", "pose"))
        if o is None:
            continue
        name = claim(o.get("name"), where)
        otype = c.string(o.get("type"), f"{where}.type", types) if "type" in o else None
        pose = _pose(c, o.get("pose"), f"{where}.pose") if "pose" in o else None
        if name and otype and pose:
            objects[name] = MovableObject(name, types[otype], pose)

    slots: dict[str, Slot] = {}
    for k, s in enumerate(_as_list(c, top.get("slots", []), "slots")):
        where = f"slots[{k}]"
        s = c.mapping(s, where, required=("name", "pose"))
        if s is None:
            continue
        name = claim(s.get("name"), where)
        pose = _pose(c, s.get("pose"), f"{where}.pose") if "pose" in s else None
        if name and pose:
            slots[name] = Slot(name, pose)

    robot = c.string(top.get("robot", DEFAULT_ROBOT), "robot") or DEFAULT_ROBOT
    # the wall between the robot's arms (its profile's; Justin's, the thesis', for a robot without one)
    own = robot_wall(robot)
    wall = VirtualWall(own[0], own[1], enabled=False) if own else DEFAULT_WALL
    if "wall" in top:
        w = c.mapping(top["wall"], "wall", optional=("enabled", "center", "size"))
        if w is not None:
            center = c.numbers(w.get("center", list(wall.center)), "wall.center", length=3)
            size = c.numbers(w.get("size", list(wall.size)), "wall.size", length=3, positive=True)
            enabled = c.boolean(w.get("enabled", True), "wall.enabled")
            if center and size and enabled is not None:
                wall = VirtualWall(tuple(center), tuple(size), enabled)  # type: ignore[arg-type]

    start = c.string(top.get("start", "cubes_5_2"), "start") or "cubes_5_2"
    notes = top.get("notes") or []
    scene = Scene(
        name=str(top.get("name")),
        file=str(path),
        robot=robot,
        start=start,
        description=str(top.get("description", "")),
        obstacles=tuple(obstacles),
        objects=MappingProxyType(objects),
        slots=MappingProxyType(slots),
        wall=wall,
        notes=tuple(str(n) for n in notes) if isinstance(notes, list) else (str(notes),),
    )
    if not c.problems:
        _check_physical(c, scene)
    c.raise_if_any()
    return scene


def _as_list(c: Checker, value: Any, where: str) -> list:
    if value is None:
        return []
    if not isinstance(value, list):
        c.error(where, "expected a list")
        return []
    return value


def _shape(c: Checker, o: dict, where: str) -> tuple[str | None, tuple[float, ...]]:
    kinds = [k for k in ("box", "cylinder") if k in o]
    if len(kinds) != 1:
        c.error(where, "give exactly one of box: {size: [x, y, z]} or cylinder: {radius, height}")
        return None, ()
    kind = kinds[0]
    if kind == "box":
        b = c.mapping(o["box"], f"{where}.box", required=("size",))
        size = c.numbers(c.get(b, "size"), f"{where}.box.size", length=3, positive=True) if b and "size" in b else None
        return ("box", tuple(size)) if size else (None, ())
    cyl = c.mapping(o["cylinder"], f"{where}.cylinder", required=("radius", "height"))
    if cyl is None or "radius" not in cyl or "height" not in cyl:
        return None, ()
    r = c.number(cyl["radius"], f"{where}.cylinder.radius", positive=True)
    h = c.number(cyl["height"], f"{where}.cylinder.height", positive=True)
    return ("cylinder", (r, h)) if r and h else (None, ())


def _pose(c: Checker, p: Any, where: str) -> Pose | None:
    p = c.mapping(p, where, required=("x", "y", "z"), optional=("yaw", "quaternion"))
    if p is None:
        return None
    xyz = [c.number(p.get(k), f"{where}.{k}", low=-100.0, high=100.0) if k in p else None for k in ("x", "y", "z")]
    if "yaw" in p and "quaternion" in p:
        c.error(where, "give yaw or quaternion, not both")
        return None
    if any(v is None for v in xyz):
        return None
    if "quaternion" in p:
        q = c.numbers(p["quaternion"], f"{where}.quaternion", length=4)
        if q is None:
            return None
        n = math.sqrt(sum(v * v for v in q))
        if abs(n - 1.0) > 1e-3:
            c.error(f"{where}.quaternion", f"must be a unit quaternion [x, y, z, w], norm is {n:.4f}")
            return None
        return Pose(tuple(xyz), tuple(v / n for v in q))  # type: ignore[arg-type]
    yaw = c.number(p.get("yaw", 0.0), f"{where}.yaw", low=-360.0, high=360.0)
    if yaw is None:
        return None
    return Pose.from_xyz_yaw(*xyz, math.radians(yaw))  # type: ignore[misc]


def _object_type(c: Checker, where: str, name: str, t: Any) -> ObjectType | None:
    t = c.mapping(t, where, required=("grasps",), optional=("box", "cylinder", "hands", "mass", "friction", "wall"))
    if t is None:
        return None
    phys = {
        "mass_kg": c.number(t["mass"], f"{where}.mass", positive=True) if "mass" in t else None,
        "friction": c.number(t["friction"], f"{where}.friction", positive=True) if "friction" in t else None,
    }
    shape, size = _shape(c, t, where)
    if "wall" in t:  # an open box (a tray): physics builds its base and walls
        wall = c.number(t["wall"], f"{where}.wall", positive=True)
        if shape != "box" or (wall and size and (2 * wall >= min(size[0], size[1]) or wall >= size[2])):
            c.error(f"{where}.wall", "a wall belongs to a box, thinner than half its width and than its height")
        phys["wall_m"] = wall
    grasps = []
    for k, g in enumerate(_as_list(c, t.get("grasps"), f"{where}.grasps")):
        gw = f"{where}.grasps[{k}]"
        g = c.mapping(g, gw, required=("kind", "height"), optional=("yaw_step",))
        if g is None or "kind" not in g or "height" not in g:
            continue
        kind = c.string(g["kind"], f"{gw}.kind", ("top", "side"))
        h = c.number(g["height"], f"{gw}.height", positive=True)
        step = c.number(g.get("yaw_step", 15.0), f"{gw}.yaw_step", positive=True)
        if kind and h and step:
            grasps.append(_top_grasp(h, step) if kind == "top" else _side_grasp(h, step))
    if not shape:
        return None
    hands = t.get("hands", 1)
    if hands not in (1, 2) or isinstance(hands, bool):
        c.error(f"{where}.hands", f"hands must be 1 or 2, got {hands!r}")
        return None
    if hands == 2:  # one hand over each end of the object's x axis (the grasps' heights give the TCP's)
        if shape != "box" or not grasps:
            c.error(where, "a two-handed object type is a box with one grasp (its height gives the TCP's above the bottom)")
            return None
        return ObjectType(name, shape, size, _end_grasps(size[0] / 2, grasps[0].tcp_in_object.position[2], (0.0, 20.0, -20.0)), hands=2, **phys)
    return ObjectType(name, shape, size, tuple(grasps), **phys)


def object_placement(obj: ObjectType, pose: Pose) -> pin.SE3:
    """World pose of an object's geometry centre."""
    return pose.to_se3() * obj.center_offset()


def _check_physical(c: Checker, scene: Scene) -> None:
    """Objects must rest on a support and must not interpenetrate anything."""
    req = coal.CollisionRequest()
    req.security_margin = -PENETRATION_TOLERANCE_M
    keys = list(scene.objects)
    geoms = {n: scene.objects[n].type.geometry() for n in keys}
    places = {n: object_placement(scene.objects[n].type, scene.objects[n].pose) for n in keys}
    for k, n in enumerate(keys):
        o = scene.objects[n]
        where = f"objects[{k}]"
        z = o.pose.position[2]
        if scene.support_under(o.pose) is None:
            under = [s for s in scene.supports if s.contains_xy(o.pose.position[0], o.pose.position[1])]
            if under:
                dz = z - max(s.top_z() for s in under)
                c.error(
                    f"{where}.pose.z",
                    f"object {n!r} is {'floating' if dz > 0 else 'sunk'} {abs(dz) * 1000:.1f} mm {'above' if dz > 0 else 'into'} support {under[0].name!r} (top at z = {under[0].top_z():.3f} m)",
                )
            else:
                c.error(
                    f"{where}.pose",
                    f"object {n!r} at ({o.pose.position[0]:.3f}, {o.pose.position[1]:.3f}) is not over any support ({', '.join(s.name for s in scene.supports) or 'none defined'})",
                )
        for m in keys[k + 1 :]:
            res = coal.CollisionResult()
            if coal.collide(geoms[n], _tf(places[n]), geoms[m], _tf(places[m]), req, res):
                c.error(where, f"object {n!r} interpenetrates object {m!r}")
        for ob in scene.obstacles:
            res = coal.CollisionResult()
            if coal.collide(geoms[n], _tf(places[n]), ob.geometry(), _tf(ob.pose.to_se3()), req, res):
                c.error(where, f"object {n!r} interpenetrates obstacle {ob.name!r}")
    for k, (n, s) in enumerate(scene.slots.items()):
        if scene.support_under(s.pose) is None:
            c.error(
                f"slots[{k}].pose",
                f"slot {n!r} at z = {s.pose.position[2]:.3f} m is not on the top of any support ({', '.join(f'{o.name}: z = {o.top_z():.3f}' for o in scene.supports) or 'none defined'})",
            )


def _tf(M: pin.SE3) -> coal.Transform3s:
    return coal.Transform3s(M.rotation, M.translation)

"""The robot as data: a URDF plus a profile YAML become one immutable ``RobotSpec``."""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from robots.checks import Checker, load_yaml
from robots.errors import InputFileError, Problem, UnknownNameError

log = logging.getLogger(__name__)

ROBOTS_DIR = Path(__file__).resolve().parent
SIDES = ("left", "right")


HAND_OPEN, HAND_CLOSED = "open", "closed"  # the hand states the task language names (open / close, an empty grasp)


@dataclass(frozen=True)
class ArmSpec:
    """One arm: its joint group, hand, IK frame (mount), TCP frame and hand bodies.

    ``hand_shapes`` maps what the executor needs of the hand -- ``open``, ``closed`` and,
    per object shape (``box``, ``cylinder``), the grasp it closes to -- onto the names of the
    hand's configurations in the profile (``hand_shapes:`` of the arm; ``open`` and
    ``closed`` default to configurations of those names).
    """

    side: str
    group: str
    hand: str
    mount: str
    tcp: str
    hand_links: tuple[str, ...]
    ik: str  # "srs" (analytical) or "dls" (numerical)
    hand_shapes: tuple[tuple[str, str], ...] = ((HAND_OPEN, HAND_OPEN), (HAND_CLOSED, HAND_CLOSED))

    def hand_shape(self, kind: str) -> str | None:
        """The hand configuration's name for ``kind`` (open, closed, an object shape), or None."""
        return dict(self.hand_shapes).get(kind)


@dataclass(frozen=True)
class Coupling:
    """q[joint] = gain * sum(q[s] for s in sources)."""

    joint: str
    sources: tuple[str, ...]
    gain: float


@dataclass(frozen=True)
class PhysicsSpec:
    """What a physics simulator needs beyond the URDF (profile ``physics:``), per joint in
    ``joint_names`` order: the stiffness of the position servo between command and joint
    [N m/rad or N/m] -- the thesis' linear spring (6.1.2) --, its damping ratio, the
    reflected rotor inertia (armature) [kg m^2 or kg] and the force limit [N m or N]
    (inf: none); ``squeeze``: how far past the contact a grasping finger is commanded, so that
    it presses with stiffness x squeeze (a grab closes each finger until it touches the
    object, executor/physics.py) [rad or m]."""

    stiffness: np.ndarray
    damping_ratio: float
    armature: np.ndarray
    force_limit: np.ndarray
    squeeze: np.ndarray
    #: object type -> TCP height above the object's bottom in a grasp, where physics needs
    #: another than the kinematic one (a grip that holds by friction): :meth:`RobotSpec.for_physics`
    grasp_heights: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """Everything the code knows about one robot. Build it with :func:`load_robot`.

    Joint vectors are numpy arrays in ``joint_names`` order [rad].
    """

    name: str
    description: str
    profile_path: Path
    urdf_path: Path
    model: pin.Model
    geometry: pin.GeometryModel
    joint_names: tuple[str, ...]
    lower: np.ndarray  # [rad]
    upper: np.ndarray  # [rad]
    velocity: np.ndarray  # [rad/s]
    acceleration: np.ndarray  # [rad/s^2]
    jerk: np.ndarray  # [rad/s^3]
    groups: Mapping[str, tuple[str, ...]]
    arms: Mapping[str, ArmSpec]
    couplings: tuple[Coupling, ...]
    hand_configurations: Mapping[str, Mapping[str, np.ndarray]]
    configurations: Mapping[str, np.ndarray]
    padding_m: float
    cylinders_as_capsules: bool
    disabled_pairs: frozenset[frozenset[str]]
    #: object type -> TCP height above the object's bottom in a grasp with this robot's hand
    #: (profile ``grasp_heights_m``; absent: the object type's own, sized for Justin's hand)
    grasp_heights: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    #: object type -> the step [deg] about the vertical between this hand's grasps of it
    #: (profile ``grasp_yaw_step_deg``; absent: the type's own): a parallel gripper takes a
    #: box square to a pair of its faces only (90), never across a diagonal
    grasp_yaw_steps: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    #: the profile's ``physics:`` (None: the robot cannot run in physics; robots/mjcf.py says so)
    physics: PhysicsSpec | None = None
    #: ``limits.motion_over_bound``: what our continuous timing spends over the rest-to-rest bound
    #: on this robot's tasks (bench motion) -- plan-task's time model multiplies the bound by it
    motion_over_bound: float = 1.0
    #: ``limits.band_exit_s``: what plan-task's pairing charges a step that leaves an empty hand in the
    #: shared band -- the step after it cannot run in parallel (0: nothing charged)
    band_exit_s: float = 0.0

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    def joint_index(self, joint: str) -> int:
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise UnknownNameError("joint", joint, self.joint_names) from None

    def indices(self, group: str) -> np.ndarray:
        """Indices into a joint vector of a group's joints, in the group's order."""
        return np.array([self.joint_index(j) for j in self.group(group)], dtype=int)

    def group(self, name: str) -> tuple[str, ...]:
        if name not in self.groups:
            raise UnknownNameError("group", name, self.groups)
        return self.groups[name]

    @property
    def arm_groups(self) -> tuple[str, ...]:
        """The arms' joint groups, left first (the profile's ``arms``)."""
        return tuple(self.arms[s].group for s in sorted(self.arms))

    def arm(self, side: str) -> ArmSpec:
        if side not in self.arms:
            raise UnknownNameError("arm", side, self.arms)
        return self.arms[side]

    def configuration(self, name: str) -> np.ndarray:
        """A named configuration as a fresh joint vector [rad]."""
        if name not in self.configurations:
            raise UnknownNameError("configuration", name, self.configurations)
        return self.configurations[name].copy()

    def hand_configuration(self, hand: str, name: str) -> np.ndarray:
        confs = self.hand_configurations.get(hand)
        if confs is None:
            raise UnknownNameError("hand", hand, self.hand_configurations)
        if name not in confs:
            raise UnknownNameError(f"{hand} configuration", name, confs)
        return confs[name].copy()

    def for_physics(self) -> RobotSpec:
        """This robot as physics plans it: the grasps of its ``physics: grasp_heights_m``
        (the same object where it has none)."""
        if self.physics is None or not self.physics.grasp_heights:
            return self
        other = _PHYSICS.get(id(self))
        if other is None or other[0] is not self:
            other = _PHYSICS[id(self)] = (self, dataclasses.replace(self, grasp_heights=MappingProxyType({**self.grasp_heights, **self.physics.grasp_heights})))
        return other[1]

    def open_hand(self, side: str) -> np.ndarray:
        """The hand's ``open`` configuration (its current shape where it has none)."""
        arm = self.arm(side)
        return self.hand_configuration(arm.hand, arm.hand_shape(HAND_OPEN))

    def apply_couplings(self, q: np.ndarray) -> np.ndarray:
        """A copy of q with every coupled joint set from its sources."""
        q = np.array(q, dtype=float)
        for c in self.couplings:
            q[self.joint_index(c.joint)] = c.gain * sum(q[self.joint_index(s)] for s in c.sources)
        return q

    def coupling_error(self, q: np.ndarray) -> float:
        """Largest deviation from any coupling [rad]."""
        return float(np.max(np.abs(self.apply_couplings(q) - q), initial=0.0))

    def limit_violations(self, q: np.ndarray, tol: float = 1e-9) -> list[str]:
        """Human-readable list of joints outside their limits."""
        out = []
        for i in np.flatnonzero((q < self.lower - tol) | (q > self.upper + tol)):
            out.append(
                f"{self.joint_names[i]} = {np.degrees(q[i]):.2f} deg outside [{np.degrees(self.lower[i]):.1f}, {np.degrees(self.upper[i]):.1f}]"
            )
        return out

    def neutral(self) -> np.ndarray:
        """Zero joint vector, clipped into the limits, couplings applied."""
        return self.apply_couplings(np.clip(np.zeros(self.nq), self.lower, self.upper))


def _shapes(c, raw, where: str) -> dict[str, str]:
    """An arm's ``hand_shapes`` mapping (kind -> hand configuration name); checked as strings."""
    if raw is None:
        return {}
    m = c.mapping(raw, where)
    out = {}
    for k, v in (m or {}).items():
        name = c.string(v, f"{where}.{k}")
        if name:
            out[str(k)] = name
    return out


DEFAULT_ROBOT = "justin"  # the robot of a scene that names none, and of `bimanual robot`


def load_robot(name_or_path: str | Path = DEFAULT_ROBOT) -> RobotSpec:
    """Load a robot by name (a folder under ``robots/``) or by its profile path.

    Raises:
        UnknownNameError: no such robot folder.
        InputFileError: the profile has problems (all of them are listed).
    """
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        candidates = sorted(p.parent.name for p in ROBOTS_DIR.glob("*/profile.yaml"))
        if str(name_or_path) not in candidates:
            raise UnknownNameError("robot", str(name_or_path), candidates)
        path = ROBOTS_DIR / str(name_or_path) / "profile.yaml"
    # a spec is immutable: one per profile file as it stands (a changed profile or URDF is read anew)
    key = _file_key(path)
    spec = _LOADED.get(key) if key is not None else None
    if spec is None or _file_key(spec.urdf_path) != _URDF_KEYS.get(key):
        spec = _from_profile(path)
        if key is not None:
            _LOADED[key] = spec
            _URDF_KEYS[key] = _file_key(spec.urdf_path)
    return spec


_LOADED: dict[tuple, RobotSpec] = {}
_PHYSICS: dict[int, tuple[RobotSpec, RobotSpec]] = {}  # a spec -> (it, its physics twin)
_URDF_KEYS: dict[tuple, tuple | None] = {}


def _file_key(path) -> tuple | None:
    try:
        st = Path(path).stat()
    except OSError:
        return None
    return (str(Path(path).resolve()), st.st_mtime_ns, st.st_size)


def robot_wall(robot: str) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """The virtual wall between the robot's arms -- its profile's ``collision.wall`` (center,
    size [m]) -- for a scene that states none; None where the robot or its wall is not known.
    Read from the profile alone (a scene is loaded before its robot's URDF)."""
    path = ROBOTS_DIR / robot / "profile.yaml"
    key = _file_key(path)
    if key is None:
        return None
    if key not in _WALLS:  # read once per profile as it stands (1.8 ms: a fifth of a scene's load)
        raw = load_yaml(path)
        col = raw.get("collision") if isinstance(raw, dict) else None
        got = None
        if isinstance(col, dict) and "wall" in col:
            c = Checker(str(path))
            got = _wall(c, col["wall"])
            c.raise_if_any()
        _WALLS[key] = got
    return _WALLS[key]


_WALLS: dict[tuple, tuple | None] = {}


def _wall(c: Checker, w) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    w = c.mapping(w, "collision.wall", required=("center", "size"))
    if w is None:
        return None
    center = c.numbers(w.get("center"), "collision.wall.center", length=3)
    size = c.numbers(w.get("size"), "collision.wall.size", length=3, positive=True)
    return (tuple(center), tuple(size)) if center and size else None


def _from_profile(path: Path) -> RobotSpec:
    raw = load_yaml(path)
    c = Checker(str(path))
    top = c.mapping(
        raw,
        "",
        required=("name", "urdf", "groups", "arms", "limits", "collision", "configurations"),
        optional=("description", "couplings", "hands", "grasp_heights_m", "grasp_yaw_step_deg", "physics"),
    )
    c.raise_if_any()
    assert top is not None
    urdf_path = (path.parent / str(top["urdf"])).resolve()
    if not urdf_path.is_file():
        raise InputFileError([Problem(str(path), "urdf", f"file not found: {urdf_path}")])
    try:
        model = pin.buildModelFromUrdf(str(urdf_path))
        geometry = pin.buildGeomFromUrdf(model, str(urdf_path), pin.GeometryType.COLLISION)
    except (RuntimeError, ValueError) as exc:
        raise InputFileError([Problem(str(urdf_path), "", f"cannot load URDF: {exc}")]) from None
    joints = tuple(model.names[i] for i in range(1, model.njoints))
    if any(model.nqs[i] != 1 for i in range(1, model.njoints)):
        raise InputFileError([Problem(str(urdf_path), "", "only revolute and prismatic joints are supported")])
    order = np.argsort([model.idx_qs[i] for i in range(1, model.njoints)])
    joints = tuple(joints[i] for i in order)
    frames = {f.name for f in model.frames}

    groups: dict[str, tuple[str, ...]] = {}
    for gname, members in (c.mapping(top["groups"], "groups") or {}).items():
        if not isinstance(members, list) or not members:
            c.error(f"groups.{gname}", "expected a non-empty list of joint names")
            continue
        for k, j in enumerate(members):
            c.string(j, f"groups.{gname}[{k}]", joints)
        groups[str(gname)] = tuple(str(j) for j in members)

    arms: dict[str, ArmSpec] = {}
    for side, a in (c.mapping(top["arms"], "arms") or {}).items():
        p = f"arms.{side}"
        if side not in SIDES:
            c.error(p, f"arm names are {', '.join(SIDES)}")
            continue
        a = c.mapping(a, p, required=("group", "hand", "mount", "tcp", "hand_links"), optional=("ik", "hand_shapes"))
        if a is None or any(k not in a for k in ("group", "hand", "mount", "tcp", "hand_links")):
            continue
        c.string(a["group"], f"{p}.group", groups)
        c.string(a["hand"], f"{p}.hand", groups)
        c.string(a["mount"], f"{p}.mount", frames)
        c.string(a["tcp"], f"{p}.tcp", frames)
        links = a["hand_links"] if isinstance(a["hand_links"], list) else []
        for k, link in enumerate(links):
            c.string(link, f"{p}.hand_links[{k}]", frames)
        arms[side] = ArmSpec(
            side,
            a["group"],
            a["hand"],
            a["mount"],
            a["tcp"],
            tuple(links),
            c.string(a.get("ik", "srs"), f"{p}.ik", ("srs", "dls")) or "dls",
            tuple({HAND_OPEN: HAND_OPEN, HAND_CLOSED: HAND_CLOSED, **_shapes(c, a.get("hand_shapes"), f"{p}.hand_shapes")}.items()),
        )

    couplings = []
    for k, cp in enumerate(top.get("couplings") or []):
        cp = c.mapping(cp, f"couplings[{k}]", required=("joint", "sources", "gain"))
        if cp is None or any(x not in cp for x in ("joint", "sources", "gain")):
            continue
        c.string(cp["joint"], f"couplings[{k}].joint", joints)
        for s, src in enumerate(cp["sources"] or []):
            c.string(src, f"couplings[{k}].sources[{s}]", joints)
        gain = c.number(cp["gain"], f"couplings[{k}].gain")
        couplings.append(Coupling(cp["joint"], tuple(cp["sources"] or ()), gain or 0.0))

    lim = c.mapping(top["limits"], "limits", required=("acceleration_rad_s2", "jerk_rad_s3"), optional=("motion_over_bound", "band_exit_s"))
    acc = _per_joint(c, c.get(lim, "acceleration_rad_s2"), "limits.acceleration_rad_s2", joints, groups) if lim else None
    jerk = _per_joint(c, c.get(lim, "jerk_rad_s3"), "limits.jerk_rad_s3", joints, groups) if lim else None

    col = c.mapping(top["collision"], "collision", required=("padding_m",), optional=("cylinders_as_capsules", "disabled_pairs", "wall"))
    if col and "wall" in col:
        _wall(c, col["wall"])  # read by scenes (robot_wall); its problems reported with the rest
    padding = c.number(c.get(col, "padding_m"), "collision.padding_m", low=0.0, high=0.1) if col else None
    capsules = bool(c.get(col, "cylinders_as_capsules", False)) if col else False
    links = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    disabled = set()
    for k, pair in enumerate(c.get(col, "disabled_pairs", []) or [] if col else []):
        if not (isinstance(pair, list) and len(pair) == 2):
            c.error(f"collision.disabled_pairs[{k}]", "expected a pair of link names")
            continue
        for s in range(2):
            c.string(pair[s], f"collision.disabled_pairs[{k}][{s}]", links)
        disabled.add(frozenset(pair))

    lower = np.array([model.lowerPositionLimit[model.idx_qs[model.getJointId(j)]] for j in joints])
    upper = np.array([model.upperPositionLimit[model.idx_qs[model.getJointId(j)]] for j in joints])
    velocity = np.array([model.velocityLimit[model.idx_vs[model.getJointId(j)]] for j in joints])

    # values in the profile: degrees for revolute joints, metres for prismatic ones
    prismatic = np.array([model.joints[model.getJointId(j)].shortname() in _PRISMATIC for j in joints])
    hands: dict[str, dict[str, np.ndarray]] = {}
    for hand, confs in (c.mapping(top.get("hands") or {}, "hands", optional=list(groups)) or {}).items():
        n = len(groups.get(hand, ()))
        hands[hand] = {}
        for cname, vals in (c.mapping(confs, f"hands.{hand}") or {}).items():
            v = c.numbers(vals, f"hands.{hand}.{cname}", length=n)
            if v is not None:
                hands[hand][cname] = _to_si(v, prismatic[[joints.index(j) for j in groups[hand]]])

    spec_partial = dict(joints=joints, groups=groups, hands=hands, prismatic=prismatic)
    configurations: dict[str, np.ndarray] = {}
    for cname, conf in (c.mapping(top["configurations"], "configurations") or {}).items():
        q = _configuration(c, f"configurations.{cname}", conf, spec_partial)
        if q is not None:
            configurations[cname] = q
    c.raise_if_any()

    spec = RobotSpec(
        name=str(top["name"]),
        description=str(top.get("description", "")),
        profile_path=path.resolve(),
        urdf_path=urdf_path,
        model=model,
        geometry=geometry,
        joint_names=joints,
        lower=lower,
        upper=upper,
        velocity=velocity,
        acceleration=acc,
        jerk=jerk,
        groups=MappingProxyType(groups),
        arms=MappingProxyType(arms),
        couplings=tuple(couplings),
        hand_configurations=MappingProxyType({k: MappingProxyType(v) for k, v in hands.items()}),
        configurations=MappingProxyType({}),
        padding_m=float(padding),
        cylinders_as_capsules=capsules,
        disabled_pairs=frozenset(disabled),
        grasp_heights=MappingProxyType(_grasp_heights(c, top.get("grasp_heights_m"))),
        grasp_yaw_steps=MappingProxyType(_per_type(c, top.get("grasp_yaw_step_deg"), "grasp_yaw_step_deg", 1.0, 360.0)),
        physics=_physics(c, top.get("physics"), joints, groups, prismatic),
        motion_over_bound=float(c.number(lim.get("motion_over_bound", 1.0), "limits.motion_over_bound") or 1.0) if lim else 1.0,
        band_exit_s=float(c.number(lim.get("band_exit_s", 0.0), "limits.band_exit_s", low=0.0) or 0.0) if lim else 0.0,
    )
    # Coupled joints are derived, so a configuration only has to give its sources;
    # a given value that disagrees with the coupling is an error (checked below).
    for cname, q in configurations.items():
        qc = spec.apply_couplings(q)
        if np.max(np.abs(qc - q)) > np.radians(0.011):  # the thesis prints 2 decimals
            c.error(f"configurations.{cname}", f"violates the coupling by {np.degrees(np.max(np.abs(qc - q))):.3f} deg")
        for v in spec.limit_violations(qc):
            c.error(f"configurations.{cname}", v)
        configurations[cname] = qc
    c.raise_if_any()
    object.__setattr__(spec, "configurations", MappingProxyType(configurations))
    return spec


def _configuration(c: Checker, path: str, conf, spec: dict) -> np.ndarray | None:
    joints, groups, hands = spec["joints"], spec["groups"], spec["hands"]
    conf = c.mapping(conf, path, optional=list(groups))
    if conf is None:
        return None
    q = np.zeros(len(joints))
    ok = True
    for gname, vals in conf.items():
        if gname not in groups:
            continue
        idx = [joints.index(j) for j in groups[gname]]
        if isinstance(vals, str):
            if vals not in hands.get(gname, {}):
                c.error(
                    f"{path}.{gname}", f"unknown {gname} configuration {vals!r}; available: {', '.join(hands.get(gname, {})) or '(none)'}"
                )
                ok = False
                continue
            q[idx] = hands[gname][vals]
        else:
            v = c.numbers(vals, f"{path}.{gname}", length=len(idx))
            if v is None:
                ok = False
                continue
            q[idx] = _to_si(v, spec["prismatic"][idx])
    return q if ok else None


_PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


def _physics(c: Checker, raw, joints: tuple[str, ...], groups: dict, prismatic: np.ndarray) -> PhysicsSpec | None:
    """The profile's ``physics:`` section; every joint needs a stiffness (a joint left out is
    named: no silent default that makes a robot stiffer than it is)."""
    if raw is None:
        return None
    p = c.mapping(raw, "physics", required=("stiffness", "damping_ratio"), optional=("armature", "force_limit", "squeeze", "grasp_heights_m"))
    if p is None or "stiffness" not in p:
        return None
    stiffness = _joint_values(c, p["stiffness"], "physics.stiffness", joints, groups, positive=True)
    armature = _joint_values(c, p.get("armature", {}), "physics.armature", joints, groups, fill=0.0)
    force = _joint_values(c, p.get("force_limit", {}), "physics.force_limit", joints, groups, positive=True, fill=math.inf)
    squeeze = _joint_values(c, p.get("squeeze", {}), "physics.squeeze", joints, groups, fill=0.0)
    zeta = c.number(p.get("damping_ratio"), "physics.damping_ratio", positive=True)
    if stiffness is None or armature is None or force is None or squeeze is None or zeta is None:
        return None
    return PhysicsSpec(stiffness, zeta, armature, force, _to_si(squeeze, prismatic),
                       MappingProxyType(_grasp_heights(c, p.get("grasp_heights_m"))))  # fmt: skip


def _joint_values(c: Checker, value, path: str, joints: tuple[str, ...], groups: dict, *, positive: bool = False, fill: float | None = None):
    """Per joint: a number for all, or per group (or ``default``) a number or a list; a joint
    with no value gets ``fill``, or (``fill`` None) is an error that names it."""
    if not isinstance(value, dict):
        value = {"default": value}
    out = np.full(len(joints), np.nan)
    if "default" in value:
        d = c.number(value["default"], f"{path}.default", positive=positive)
        out[:] = np.nan if d is None else d
    for gname, v in value.items():
        if gname == "default":
            continue
        if gname not in groups:
            c.error(f"{path}.{gname}", f"unknown group; groups: {', '.join(groups)}")
            continue
        idx = [joints.index(j) for j in groups[gname]]
        vals = c.numbers(v if isinstance(v, list) else [v] * len(idx), f"{path}.{gname}", length=len(idx))
        if vals is not None:
            if positive and any(x <= 0 for x in vals):
                c.error(f"{path}.{gname}", "every value must be positive")
            out[idx] = vals
    missing = [j for j, v in zip(joints, out, strict=True) if np.isnan(v)]
    if missing and fill is None:
        c.error(path, f"no value for {', '.join(missing)}: give each joint's group (or a 'default')")
        return None
    return np.where(np.isnan(out), fill if fill is not None else 0.0, out)


def _grasp_heights(c: Checker, raw) -> dict[str, float]:
    return _per_type(c, raw, "grasp_heights_m", 0.0, 1.0)


def _per_type(c: Checker, raw, path: str, low: float, high: float) -> dict[str, float]:
    """A mapping object type -> number within [low, high]."""
    out = {}
    for name, h in (c.mapping(raw, path) or {} if raw is not None else {}).items():
        v = c.number(h, f"{path}.{name}", low=low, high=high)
        if v is not None:
            out[str(name)] = v
    return out


def _to_si(values, prismatic: np.ndarray) -> np.ndarray:
    """Profile values to joint values: degrees -> rad for revolute joints, metres stay metres."""
    v = np.asarray(values, float)
    return np.where(prismatic, v, np.radians(v))


def _per_joint(c: Checker, value, path: str, joints: tuple[str, ...], groups: dict) -> np.ndarray | None:
    """A limit for every joint: one positive number for all, or per group a number or a list
    (a joint left without one is an error that names it)."""
    return _joint_values(c, value, path, joints, groups, positive=True)

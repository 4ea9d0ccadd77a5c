"""The MuJoCo model of a robot and a scene, generated from the URDF (as pinocchio reads it),
the profile's ``physics:`` and the scene -- no hand-written MJCF per robot (issue 21.1).

* One body per joint, in pinocchio's tree: the URDF's inertials (a fixed link's merged into
  its parent's, as pinocchio does), the collision primitives as geoms (cylinders become
  capsules where the profile says so; no padding: physics sees the real sizes).
* A position servo per joint whose gain is the joint's stiffness (the thesis' linear spring
  between command and joint, 6.1.2), critically damped from the joint's inertia at the start
  (kv = 2 zeta sqrt(k (M_ii + armature))); a coupled joint (Justin's chest) has its own servo,
  commanded by the coupling, so it keeps its compliance; finger servos are force-limited, so a
  grasp holds by friction alone.
* Supports and obstacles are static geoms, movable objects free bodies with their type's
  mass and friction; gravity is on.

Solver settings, and why: a 2 ms step (500 Hz, the command rate); sleeping islands (MuJoCo's
``mjENBL_SLEEP``: an object at rest costs nothing until something touches it, which makes a
step with 22 resting cubes ~3x faster); ``implicitfast``
integration (servo damping integrated implicitly: stable with stiff servos and light
fingers); elliptic friction cones with ``impratio`` 10 (MuJoCo's advice against slip in
grasps: frictional constraints ten times harder than normal ones) and 10 iterations of the
noslip solver (MuJoCo's soft friction otherwise lets a held cube creep ~0.2 mm/s); condim 4 on fingers and
objects (torsional friction: a cube does not spin between two fingertips); contacts of finger
pads and objects with a 4 ms time constant (``GRIP_SOLREF``); 0.1 kg m^2 of armature on arm
joints (the profile's).

What physics needs and a robot or scene lacks -- a moving body without mass, a joint without
stiffness, an object type without mass or friction -- is one :class:`InputFileError` naming
it; nothing is filled in silently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import coal
import mujoco
import numpy as np
import pinocchio as pin

from robots.errors import InputFileError, Problem
from robots.scene import Scene, object_placement
from robots.spec import RobotSpec
from robots.world import Pose

TIMESTEP_S = 0.002
IMPRATIO = 10.0
NOSLIP_ITERATIONS = 10  # MuJoCo's post-pass that removes friction creep: a lifted cube slips 0.03 mm in 10 s, not 1.9
FINGER_FRICTION = 1.0  # rubber finger pads
PAD_TORSION_M = 0.02  # ... and their torsional friction (a pad's contact patch ~2 cm across): a held cube does not pivot
ROBOT_FRICTION = 0.5
SUPPORT_FRICTION = 0.6  # a wooden table top
MIN_MASS_KG = 1e-4
#: contacts of finger pads and objects: a time constant of 4 ms (twice the step, MuJoCo's
#: stable minimum) instead of its default 20 ms -- softer contacts let a held cube creep out
#: of the fingers by 4-7 mm in a carry, these by ~1-2 mm
GRIP_SOLREF = (0.004, 1.0)


@dataclass
class PhysicsModel:
    """A compiled model and where the robot's joints and the scene's objects live in it."""

    spec: mujoco.MjSpec
    model: mujoco.MjModel
    qpos: np.ndarray  # per robot joint (joint_names order): its qpos address
    dof: np.ndarray  # ... its dof address
    actuator: np.ndarray  # ... its actuator
    objects: dict[str, int]  # object -> free body id
    object_qpos: dict[str, int]  # object -> qpos address of its free joint (x y z qw qx qy qz)
    owner: list[tuple[str, str]]  # per geom: ("robot", link) | ("object", name) | ("obstacle", name)
    #: with ``welds``: (side, object) -> an inactive weld of the object to that hand's TCP body
    #: (the "ideal grasp" ablation: executor/physics.py activates it at a grab)
    welds: dict[tuple[str, str], int] = field(default_factory=dict)

    def to_xml(self) -> str:
        return self.spec.to_xml()


def require_physics(spec: RobotSpec, scene: Scene, objects) -> list[Problem]:
    """What physics needs and the robot or the scene lacks (empty: nothing)."""
    problems = []
    if spec.physics is None:
        problems.append(Problem(str(spec.profile_path), "physics", "this robot has no physics: section (stiffness per joint, damping_ratio)"))
    m = spec.model
    for j in range(1, m.njoints):
        if m.inertias[j].mass < MIN_MASS_KG and not _carries_mass(m, j):
            problems.append(Problem(str(spec.urdf_path), m.names[j], f"joint {m.names[j]} moves a body without mass or inertia"))
    for name in objects:
        t = scene.object(name).type
        missing = [k for k, v in (("mass", t.mass_kg), ("friction", t.friction)) if v is None]
        if missing:
            problems.append(Problem(str(scene.file), f"object_types.{t.name}", f"object type {t.name} (of {name}) has no {' or '.join(missing)}"))
    return problems


def _carries_mass(m: pin.Model, j: int) -> bool:
    """A massless intermediate body (a finger's abduction joint before its first link) is
    fine in MuJoCo when a body below it has mass."""
    return any(m.inertias[k].mass >= MIN_MASS_KG for k in range(j + 1, m.njoints) if below(m, k, j))


def below(m: pin.Model, k: int, j: int) -> bool:
    """Joint ``k`` is ``j`` or moves with it (pinocchio's tree)."""
    while k > 0:
        if k == j:
            return True
        k = m.parents[k]
    return False


def build(spec: RobotSpec, scene: Scene, objects: dict[str, Pose], q: np.ndarray, welds: bool = False) -> PhysicsModel:
    """The model with the robot at ``q`` and the movable ``objects`` at their poses (a held
    object is among them, where the hand holds it); ``welds``: an inactive weld per hand and
    object, for the ideal-grasp ablation."""
    problems = require_physics(spec, scene, objects)
    if problems:
        raise InputFileError(problems)
    phys = spec.physics
    assert phys is not None
    ms = mujoco.MjSpec()
    ms.modelname = f"{spec.name}__{scene.name}"
    ms.compiler.degree = False
    opt = ms.option
    opt.timestep, opt.integrator, opt.cone, opt.impratio = TIMESTEP_S, mujoco.mjtIntegrator.mjINT_IMPLICITFAST, mujoco.mjtCone.mjCONE_ELLIPTIC, IMPRATIO
    opt.gravity = [0.0, 0.0, -9.81]
    opt.noslip_iterations = NOSLIP_ITERATIONS
    opt.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP  # objects at rest sleep until touched: 3x faster with 22 cubes
    owner: dict[str, tuple[str, str]] = {}  # geom name -> what it is
    m = spec.model
    links = _joint_links(m)
    fingers = {link for a in spec.arms.values() for link in a.hand_links}
    bodies = {0: ms.worldbody}
    for j in range(1, m.njoints):
        M = m.jointPlacements[j]
        b = bodies[m.parents[j]].add_body(name=links[j], pos=M.translation, quat=_wxyz(M.rotation))
        inertia = m.inertias[j]
        b.mass = max(float(inertia.mass), MIN_MASS_KG)
        b.ipos = inertia.lever
        I = inertia.inertia  # noqa: E741 -- about the centre of mass
        b.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]] if inertia.mass >= MIN_MASS_KG else [1e-8, 1e-8, 1e-8, 0, 0, 0]
        b.explicitinertial = True
        S = _subspace(m, j)
        k = spec.joint_index(m.names[j])
        jt = b.add_joint(name=m.names[j], type=mujoco.mjtJoint.mjJNT_HINGE if np.linalg.norm(S[3:]) > 0.5 else mujoco.mjtJoint.mjJNT_SLIDE)
        jt.axis = S[3:] if jt.type == mujoco.mjtJoint.mjJNT_HINGE else S[:3]
        jt.range, jt.limited = [float(spec.lower[k]), float(spec.upper[k])], True
        jt.armature = float(phys.armature[k])
        bodies[j] = b
    for go in spec.geometry.geometryObjects:
        link = m.frames[go.parentFrame].name
        kw = _geom(go.geometry, spec.cylinders_as_capsules)
        g = bodies[go.parentJoint].add_geom(name=go.name, pos=go.placement.translation, quat=_wxyz(go.placement.rotation), **kw)
        g.friction = [FINGER_FRICTION, PAD_TORSION_M, 0.0001] if link in fingers else [ROBOT_FRICTION, 0.005, 0.0001]
        g.condim = 4 if link in fingers else 3
        if link in fingers:
            g.solref = list(GRIP_SOLREF)
        g.rgba = [0.75, 0.75, 0.8, 1.0]
        owner[go.name] = ("robot", link)
    for ob in scene.obstacles:
        kw = _geom(ob.geometry(), False)
        g = ms.worldbody.add_geom(name=f"obstacle:{ob.name}", pos=ob.pose.position, quat=_wxyz(ob.pose.to_se3().rotation), **kw)
        g.friction, g.rgba = [SUPPORT_FRICTION, 0.005, 0.0001], [0.55, 0.45, 0.35, 1.0]
        owner[g.name] = ("obstacle", ob.name)
    for name, pose in objects.items():
        t = scene.object(name).type
        M = object_placement(t, pose)
        b = ms.worldbody.add_body(name=f"object:{name}", pos=pose.position, quat=_wxyz(pose.to_se3().rotation))
        b.add_freejoint(name=f"object:{name}")
        centre = (pose.to_se3().inverse() * M).translation
        parts = _walled(t) if t.wall_m else [("", centre, _geom(t.geometry(), False))]
        volume = sum(float(np.prod(kw["size"])) for _, _, kw in parts)
        for suffix, pos, kw in parts:
            g = b.add_geom(name=f"object:{name}{suffix}", pos=pos, **kw)
            g.mass = float(t.mass_kg) * (float(np.prod(kw["size"])) / volume if t.wall_m else 1.0)
            g.friction, g.condim, g.rgba = [float(t.friction), 0.005, 0.0001], 4, [0.9, 0.6, 0.2, 1.0]
            g.solref = list(GRIP_SOLREF)
            owner[g.name] = ("object", name)
    _exclude(ms, spec, links, fingers)
    weld_names = {}
    if welds:
        for side, arm in spec.arms.items():
            hand_body = links[m.frames[m.getFrameId(arm.tcp)].parentJoint]
            for name in objects:
                e = ms.add_equality(name=f"weld:{side}:{name}", type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
                                    name1=hand_body, name2=f"object:{name}", active=False)  # fmt: skip
                e.solref = list(GRIP_SOLREF)
                weld_names[(side, name)] = e.name
    for k, jn in enumerate(spec.joint_names):
        a = ms.add_actuator(name=jn, target=jn, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=float(phys.stiffness[k]), kv=0.0)
        if math.isfinite(phys.force_limit[k]):
            a.forcelimited, a.forcerange = True, [-float(phys.force_limit[k]), float(phys.force_limit[k])]
    model = ms.compile()
    out = PhysicsModel(
        ms,
        model,
        np.array([model.jnt_qposadr[model.joint(j).id] for j in spec.joint_names]),
        np.array([model.jnt_dofadr[model.joint(j).id] for j in spec.joint_names]),
        np.array([model.actuator(j).id for j in spec.joint_names]),
        {n: model.body(f"object:{n}").id for n in objects},
        {n: model.jnt_qposadr[model.joint(f"object:{n}").id] for n in objects},
        [owner[model.geom(g).name] for g in range(model.ngeom)],
        {k: model.equality(n).id for k, n in weld_names.items()},
    )
    _damp(out, q, phys.damping_ratio)
    return out


def _walled(t) -> list[tuple[str, np.ndarray, dict]]:
    """An open box (a tray, ``ObjectType.wall_m``) as a base and four walls, in the object
    frame (its origin at the bottom centre): (name suffix, centre, geom)."""
    x, y, z = (s / 2 for s in t.size)
    w = t.wall_m / 2
    box = mujoco.mjtGeom.mjGEOM_BOX
    parts = [(":base", np.array([0.0, 0.0, w]), [x, y, w])]
    parts += [(f":wall{sign:+.0f}x", np.array([sign * (x - w), 0.0, z]), [w, y, z]) for sign in (1.0, -1.0)]
    parts += [(f":wall{sign:+.0f}y", np.array([0.0, sign * (y - w), z]), [x - 2 * w, w, z]) for sign in (1.0, -1.0)]
    return [(n, c, {"type": box, "size": size}) for n, c, size in parts]


def _damp(pm: PhysicsModel, q: np.ndarray, zeta: float) -> None:
    """Critical damping per servo from the joint-space inertia at ``q`` (plus armature)."""
    model = pm.model
    data = mujoco.MjData(model)
    data.qpos[pm.qpos] = q
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    for k, a in enumerate(pm.actuator):
        kp = model.actuator_gainprm[a, 0]
        inertia = M[pm.dof[k], pm.dof[k]]  # includes the armature
        model.actuator_biasprm[a, 2] = -2.0 * zeta * math.sqrt(kp * inertia)


def _exclude(ms: mujoco.MjSpec, spec: RobotSpec, links: dict[int, str], fingers: set[str]) -> None:
    """No contacts between bodies our collision model never checks: the profile's disabled
    pairs, the bodies of one hand (they touch by construction), a body and the world-fixed base."""
    m = spec.model
    body_of = {}  # link -> body (joint) it is rigidly part of
    for f in m.frames:
        if f.type == pin.FrameType.BODY:
            body_of[f.name] = f.parentJoint
    pairs = set()
    for pair in spec.disabled_pairs:
        a, b = sorted(pair)
        pairs.add(tuple(sorted((body_of[a], body_of[b]))))
    for arm in spec.arms.values():
        js = sorted({body_of[link] for link in arm.hand_links})
        pairs.update((a, b) for i, a in enumerate(js) for b in js[i + 1 :])
    for j in range(1, m.njoints):
        if m.parents[j] == 0:
            pairs.add((0, j))
    for a, b in sorted(pairs):
        if a != b:
            ms.add_exclude(bodyname1="world" if a == 0 else links[a], bodyname2=links[b])


def _joint_links(m: pin.Model) -> dict[int, str]:
    """The link each joint moves (the first body frame on it)."""
    out: dict[int, str] = {}
    for f in m.frames:
        if f.type == pin.FrameType.BODY and f.parentJoint not in out and f.parentJoint > 0:
            out[f.parentJoint] = f.name
    for j in range(1, m.njoints):
        out.setdefault(j, f"{m.names[j]}_body")
    return out


def _subspace(m: pin.Model, j: int) -> np.ndarray:
    jm = m.joints[j]
    jd = jm.createData()
    jm.calc(jd, np.zeros(jm.nq))
    return np.asarray(jd.S).ravel()


def _geom(g, capsules: bool) -> dict:
    if isinstance(g, coal.Box):
        return {"type": mujoco.mjtGeom.mjGEOM_BOX, "size": list(g.halfSide)}
    if isinstance(g, coal.Capsule):
        return {"type": mujoco.mjtGeom.mjGEOM_CAPSULE, "size": [g.radius, g.halfLength, 0.0]}
    if isinstance(g, coal.Cylinder):
        kind = mujoco.mjtGeom.mjGEOM_CAPSULE if capsules else mujoco.mjtGeom.mjGEOM_CYLINDER
        return {"type": kind, "size": [g.radius, g.halfLength, 0.0]}
    if isinstance(g, coal.Sphere):
        return {"type": mujoco.mjtGeom.mjGEOM_SPHERE, "size": [g.radius, 0.0, 0.0]}
    raise InputFileError([Problem("", type(g).__name__, f"physics has no geom for a {type(g).__name__}")])


def _wxyz(R: np.ndarray) -> list[float]:
    x, y, z, w = pin.Quaternion(R).coeffs()
    return [float(w), float(x), float(y), float(z)]


def empty_scene(spec: RobotSpec) -> Scene:
    """No supports, obstacles or objects: the robot alone."""
    from types import MappingProxyType

    return Scene(name="empty", file="", robot=spec.name, start="", description="the robot alone", obstacles=(),
                 objects=MappingProxyType({}), slots=MappingProxyType({}), wall=None)  # type: ignore[arg-type]  # fmt: skip


def settle(spec: RobotSpec, command: np.ndarray, seconds: float = 3.0) -> np.ndarray:
    """Where the compliant robot, alone, stands after ``seconds`` under the servo ``command``."""
    pm = build(spec, empty_scene(spec), {}, command)
    data = mujoco.MjData(pm.model)
    data.qpos[pm.qpos] = command
    data.ctrl[pm.actuator] = command
    for _ in range(int(seconds / TIMESTEP_S)):
        mujoco.mj_step(pm.model, data)
    return data.qpos[pm.qpos].copy()

"""Physics simulator (MuJoCo): the runner's motions on a robot that bends, with objects that
are held by friction and can slip, fall, be pushed or land off their slot (issue 21).

The model is generated from the robot and the scene (robots/mjcf.py). Per motion:

1. the planned trajectory is checked as the kinematic simulator checks it (limits, our
   collision model): a plan that is wrong in our own model never reaches physics;
2. it becomes the servos' commands at 500 Hz (one per 2 ms step): the plan, its velocity
   feed-forward, and with ``compensate`` K^-1 times the torques of gravity and the inverse
   dynamics on the merged two-arm trajectory with what the hands carry (robots/compliance.py),
   so the robot stands where the plan says; held at its end until the robot settles;
3. the world for the next step is *measured*: joint values, every object's pose, what each
   hand really holds (a held object's grasp as it is now, slip included), so errors
   accumulate as on a robot and the next plan starts from them.

A grab opens the hand, closes each finger until it touches the object and squeezes a little
further (the profile's ``squeeze``, force-limited; nothing is welded); it fails unless the
fingers press from opposite sides. A place stops squeezing, backs the fingers off and lets
the object settle; the empty hand opens in the air, once it is OPEN_AFTER_M on its way out
(opened beside the objects placed before, its fingers could touch them). An open opens the
hand. What physics saw is in ``Execution.physics`` per motion and hand action: the TCP error
planned vs measured per arm, each held object's slip, drops (they fail the step), every
contact the plan did not intend, objects pushed or tipped, and for a two-arm motion the sag
split into each arm's own and the other's; ``finish`` gives each placed object's error.
Without compensation the plans start from the commanded joints (the thesis' robot).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin

from dsl.graph import OpKind
from executor.goals import target_pose
from executor.simulator import Execution, KinematicSimulator
from executor.world import World
from planners.trajectory import Trajectory
from robots.collision import CollisionChecker
from robots.compliance import Compliance, Payload
from robots.errors import InputFileError, Problem
from robots.grasping import PLACE_YAW_STEP_DEG
from robots.kinematics import Kinematics
from robots.mjcf import TIMESTEP_S, PhysicsModel, below, build, require_physics
from robots.scene import Scene, object_placement
from robots.spec import HAND_CLOSED
from robots.world import Pose

#: a motion planned before the one ahead of it ran starts where the plan said, not exactly where
#: physics left the robot (a sequential step's second arm): it may differ by this much and
#: the command blends the difference away
START_TOLERANCE_RAD = math.radians(1.0)
START_OVERLAP_M = 0.001  # a start with a finger deeper in an object is noted (physics pushes the object out)
SETTLE_MAX_S = 1.0  # a motion's end is held until the robot is still, at most this long
SETTLE_SPEED = 0.005  # [rad/s]: still
START_SETTLE_S = 0.5  # the robot and the objects come to rest under gravity before the first motion
HAND_MOVE_S = 0.3  # the fingers travel to their new command in this time ...
HAND_HOLD_S = 0.2  # ... and hold it this long before the hand is measured
RELAX_S = 0.15  # a hand letting go first stops squeezing, in this time, then opens
LOOSEN_RAD, LOOSEN_M = math.radians(3.0), 0.003  # a place backs the fingers off at least this much
OPEN_AFTER_M = 0.05  # a hand that let go of a placed object opens once its TCP is this far from where it let go
OPPOSED_COS = -0.5  # two grip contacts whose normals are more than 120 deg apart press from opposite sides
CLOSE_MAX_S = 1.5  # a closing hand stops after this long, touching or not
DROP_M = 0.02  # a held object 2 cm off its grasp has left the hand
PUSH_M, PUSH_RAD = 0.003, math.radians(3.0)  # an object not held that moved more was pushed
GRASPS = ("friction", "weld")  # how physics holds a grabbed object: the default, and the ideal-grasp ablation
SLIP_MARK_M = 0.002  # a held object that slipped more in its hand gets a marker on the replay page
SAMPLE_TICKS = 5  # TCP errors, contacts and drops are looked at every 10 ms
FRAME_TICKS = 25  # a replay frame every 50 ms


@dataclass
class _Motion:
    """What one motion (or hand action) did in physics."""

    tcp: dict[str, list[float]] = field(default_factory=dict)  # side -> TCP errors [m] at the samples
    contacts: dict[tuple[str, str], float] = field(default_factory=dict)  # unintended: (robot link, other) -> first time
    touches: dict[tuple[str, str], float] = field(default_factory=dict)  # every (robot link, object) contact -> first time
    physical_s: float = 0.0
    #: where and when something went wrong, for the replay's markers: {kind, t_s, at [x, y, z], text}
    marks: list[dict] = field(default_factory=list)


def physics_task(task):
    """The task as physics plans it: the robot's physics grasps (``RobotSpec.for_physics``)."""
    import dataclasses

    spec = task.spec.for_physics()
    return task if spec is task.spec else dataclasses.replace(task, spec=spec)


class PhysicsSimulator:
    """The runner's simulator on MuJoCo (``executor.simulator.Simulator``); give it a task's
    :func:`physics_task` so that the plans use the grasps physics needs."""

    name = "physics"
    irreversible = True  # what a motion did stays done: a step that fails after one is not undone (runner)

    def __init__(self, spec, scene: Scene, resolution_rad: float, *, compensate: bool = True, physics_scene: Scene | None = None,
                 record: bool = False, grasp: str = "friction") -> None:  # fmt: skip
        """``physics_scene``: the world physics runs in, if it is not the one planned in (a
        table that stands higher than the planner believes). ``grasp``: "friction" (the
        default: the fingers hold what they squeeze) or "weld", the ideal-grasp ablation -- a
        grabbed object is welded to the hand (the fingers still close on it) until it is let go."""
        if grasp not in GRASPS:
            raise ValueError(f"grasp must be one of {', '.join(GRASPS)}, got {grasp!r}")
        self.spec, self.scene, self.compensate, self.record, self.grasp = spec, scene, compensate, record, grasp
        self.physical_scene = physics_scene or scene
        problems = require_physics(spec, self.physical_scene, self.physical_scene.objects)
        missing = sorted(set(scene.objects) - set(self.physical_scene.objects))
        if missing:
            problems.append(Problem(str(self.physical_scene.file), "objects", f"the physics scene lacks {', '.join(missing)} of the task's scene"))
        if problems:  # before anything runs: one message naming what physics lacks
            raise InputFileError(problems)
        self.check = KinematicSimulator(resolution_rad)
        self.compliance = Compliance(spec)
        self.kin = Kinematics(spec)
        self.pm: PhysicsModel | None = None
        self.data: mujoco.MjData | None = None
        self.cmd = np.zeros(spec.nq)  # the servos' commands now (plan coordinates + compensation)
        self.targets: dict[str, Pose] = {}  # placed object -> where it was meant to go
        self.grasped: dict[tuple[str, str], Pose] = {}  # (side, held object) -> its grasp when that hand closed on it
        self.wall_s = 0.0
        self.physical_s = 0.0
        self.hands = {s: spec.indices(a.hand) for s, a in spec.arms.items()}
        self.springs = self.compliance.springs
        self._holding: dict[str, str] = {}  # side -> what it holds in the motion under way
        self._slip_marked: set[tuple[str, str]] = set()  # (side, object) grasps whose slip has its marker
        self._touchable: dict[str | None, set[str]] = {}  # side -> objects its hand may touch in it
        self.held: dict[str, str] = {}  # side -> what physics has the hand hold
        self._start_overlaps: dict[tuple[str, str], float] = {}
        self.believed: np.ndarray | None = None  # without compensation: the joints as the plans left them
        self._padded: CollisionChecker | None = None  # our planning model, to see where a measured hand touches
        self.damping_over_stiffness = np.zeros(spec.nq)  # kv / kp per servo (set with the model)
        self.sliding = np.array([spec.model.joints[spec.model.getJointId(j)].shortname().startswith("JointModelP") for j in spec.joint_names])
        model = spec.model
        links = {f.name: f.parentJoint for f in model.frames if f.type == pin.FrameType.BODY}
        #: per joint index: the links it moves (a finger joint stops closing when one touches)
        self.moved_by = {k: {n for n, j in links.items() if below(model, j, model.getJointId(jn))} for k, jn in enumerate(spec.joint_names)}

    # -- the model ---------------------------------------------------------------------
    def _ensure(self, world: World) -> None:
        if self.pm is not None:
            return
        objects = dict(world.state.objects)
        if self.physical_scene is not self.scene:  # a world physics has apart from the planner's: its objects stand where it says
            objects.update({n: o.pose for n, o in self.physical_scene.objects.items() if not world.state.holders_of(n)})
        for side, att in world.state.attachments.items():
            objects[att.object] = Pose.from_se3(self.kin.tcp_pose(world.q, side) * att.tcp_T_object.to_se3())
        self.pm = build(self.spec, self.physical_scene, objects, world.q, welds=self.grasp == "weld")
        if not self.compensate:
            self.believed = world.q.copy()  # the robot as its controller is commanded: where the plans start
        self.data = mujoco.MjData(self.pm.model)
        d, pm = self.data, self.pm
        self.damping_over_stiffness = -pm.model.actuator_biasprm[pm.actuator, 2] / pm.model.actuator_gainprm[pm.actuator, 0]
        self._is_robot = np.array([o[0] == "robot" for o in pm.owner])
        self._is_object = np.array([o[0] == "object" for o in pm.owner])
        d.qpos[pm.qpos] = world.q
        for name, pose in objects.items():
            a = pm.object_qpos[name]
            x, y, z, w = pose.quaternion
            d.qpos[a : a + 7] = [*pose.position, w, x, y, z]
        self.cmd = world.q.copy()  # the fingers hold their shape (a held object is squeezed below)
        self.cmd = self._command(world.q, world)
        d.ctrl[pm.actuator] = self.cmd
        mujoco.mj_forward(pm.model, d)
        self._start_overlaps = {}  # (robot link, object) -> depth [mm]: a start that puts a finger inside an object
        for c in d.contact[: d.ncon]:
            a, b = pm.owner[c.geom1], pm.owner[c.geom2]
            if {a[0], b[0]} == {"robot", "object"} and c.dist < -START_OVERLAP_M:
                link, obj = (a[1], b[1]) if a[0] == "robot" else (b[1], a[1])
                self._start_overlaps[(link, obj)] = max(self._start_overlaps.get((link, obj), 0.0), -1000 * c.dist)
        for side, att in world.state.attachments.items():
            self.grasped.setdefault((side, att.object), att.tcp_T_object)
            self.held[side] = att.object
            self._weld(side, att.object, True)
            open_, closed = self._hand_shapes(side)  # a hand holding at the start squeezes as a grab would
            self.cmd[self.hands[side]] = world.q[self.hands[side]] + np.sign(closed - open_) * self.spec.physics.squeeze[self.hands[side]]
        d.ctrl[pm.actuator] = self.cmd
        self._run(int(START_SETTLE_S / TIMESTEP_S), _Motion())
        self._measure(world)

    def start(self, world: World) -> str | None:
        """Before the first step: build the model, let the robot and the objects settle, and
        open every hand that holds nothing (a friction grasp closes from open; the plans then
        start from the world as physics measured it)."""
        self._ensure(world)
        overlaps = self._start_overlaps
        empty = {s: self._hand_shapes(s)[0] for s in self.hands if s not in world.state.attachments}
        shut = [s for s, g in empty.items() if np.max(np.abs(world.q[self.hands[s]] - g)) > 1e-3]
        if shut:
            self._move_hands({s: empty[s] for s in shut}, _Motion(), 0.0, None)
            self._run(int(HAND_HOLD_S / TIMESTEP_S), _Motion())
            self._measure(world)
        return (f"physics ({'compensated' if self.compensate else 'not compensated'}): the world settled under gravity"
                + (f"; the {' and '.join(shut)} hand{'s' if len(shut) > 1 else ''}, empty, opened before the first step (a grasp closes from open)" if shut else "")
                + "".join(f"; at the start {link} overlaps {obj} by {mm:.0f} mm: physics pushes it out" for (link, obj), mm in sorted(overlaps.items())))

    def _compensation(self, q_plan: np.ndarray, world: World, v: np.ndarray | None = None, a: np.ndarray | None = None) -> np.ndarray:
        return self.compliance.compensation(self.spec.apply_couplings(q_plan), self._payloads(world), v, a)

    def _command(self, q_plan: np.ndarray, world: World, v: np.ndarray | None = None, a: np.ndarray | None = None,
                 compensation: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
        """The servo commands that make the robot follow ``q_plan`` (moving with ``v``, ``a``):
        the plan, plus the velocity feed-forward (kv / kp) v -- a servo damps the velocity
        error, not the velocity --, plus with compensation K^-1 times the torques gravity and
        (in motion) the inverse dynamics ask, with what the hands carry (robots/compliance.py).
        The fingers keep their commands (a grab, a release and an open set them: ``effect``)."""
        cmd = self.spec.apply_couplings(q_plan)
        if v is not None:
            cmd = cmd + self.damping_over_stiffness * v
        if self.compensate:
            cmd = cmd + (compensation if compensation is not None else self._compensation(q_plan, world, v, a))
        for idx in self.hands.values():
            cmd[idx] = self.cmd[idx]
        return cmd

    def _payloads(self, world: World) -> tuple[Payload, ...]:
        out = []
        for side, att in world.state.attachments.items():
            t = self.scene.object(att.object).type
            n = len(world.state.holders_of(att.object))
            com = (att.tcp_T_object.to_se3() * t.center_offset()).translation
            out.append(Payload(side, float(t.mass_kg or 0.0) / n, com))
        return tuple(out)

    def _hand_shapes(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """The hand's open and closed configurations."""
        arm = self.spec.arm(side)
        return self.spec.open_hand(side), self.spec.hand_configuration(arm.hand, arm.hand_shape(HAND_CLOSED))

    # -- stepping ------------------------------------------------------------------------
    def _run(self, ticks: int, motion: _Motion, plan=None, t0: float = 0.0, frames: list | None = None) -> str | None:
        """Step ``ticks`` times; ``plan(i) -> (q_plan, cmd)`` gives each tick's command (None:
        hold). Samples TCP errors, contacts and drops; returns a drop's message or None."""
        pm, d = self.pm, self.data
        assert pm is not None and d is not None
        q_plan = None
        for i in range(1, ticks + 1):
            if plan is not None:
                q_plan, self.cmd = plan(i)
                d.ctrl[pm.actuator] = self.cmd
            mujoco.mj_step(pm.model, d)
            motion.physical_s += TIMESTEP_S
            if i % SAMPLE_TICKS == 0 or i == ticks:
                t = t0 + motion.physical_s
                self._contacts(motion, t)
                if q_plan is not None:
                    self._tcp_errors(motion, q_plan)
                dropped = self._dropped(t)
                if dropped:
                    message, at = dropped
                    motion.marks.append(_mark("drop", t, at, message))
                    return message
            if frames is not None and i % FRAME_TICKS == 0:
                frames.append(self._frame(t0 + motion.physical_s, q_plan))
        return None

    def _settle(self, motion: _Motion, t0: float, frames) -> str | None:
        d = self.data
        for _ in range(int(SETTLE_MAX_S / (SAMPLE_TICKS * TIMESTEP_S))):
            dropped = self._run(SAMPLE_TICKS, motion, None, t0 + motion.physical_s, frames)
            if dropped:
                return dropped
            if np.max(np.abs(d.qvel[self.pm.dof[self.springs]])) < SETTLE_SPEED:
                break
        return None

    def _measured_q(self) -> np.ndarray:
        q = self.data.qpos[self.pm.qpos].copy()
        return np.clip(q, self.spec.lower, self.spec.upper)  # physics' joint limits are soft

    def _tcp_errors(self, motion: _Motion, q_plan: np.ndarray) -> None:
        q = self._measured_q()
        for side in self.spec.arms:
            e = np.linalg.norm(self.kin.tcp_pose(q, side).translation - self.kin.tcp_pose(q_plan, side).translation)
            motion.tcp.setdefault(side, []).append(float(e))

    def _contacts(self, motion: _Motion, t: float) -> None:
        """Every contact of a robot body the plan did not intend: a link against an obstacle,
        another link or an object its hand neither holds nor is about to take."""
        pm, d = self.pm, self.data
        if d.ncon == 0:
            return
        held = set(self._holding.values())
        geoms, dist = d.contact.geom[: d.ncon], d.contact.dist[: d.ncon]
        robot = self._is_robot[geoms]  # a robot body in the contact, or an object against an object
        keep = (dist <= 0) & (robot[:, 0] | robot[:, 1] | (self._is_object[geoms[:, 0]] & self._is_object[geoms[:, 1]]))
        for (g1, g2), at in zip(geoms[keep], d.contact.pos[: d.ncon][keep], strict=True):
            a, b = pm.owner[g1], pm.owner[g2]
            if a[0] == "object" and b[0] == "object" and (a[1] in held) != (b[1] in held):  # what a hand carries hits an object
                carried, other = (a[1], b[1]) if a[1] in held else (b[1], a[1])
                motion.touches.setdefault((f"held {carried}", other), round(t, 3))
                continue
            if a[0] != "robot":
                a, b = b, a
            if a[0] != "robot":
                continue
            if b[0] == "object":
                motion.touches.setdefault((a[1], b[1]), round(t, 3))
                if b[1] in self._touchable.get(self._side_of(a[1]), ()):
                    continue
            key = (a[1], f"{b[0]}:{b[1]}" if b[0] != "robot" else b[1])
            if key not in motion.contacts:
                motion.contacts[key] = round(t, 3)
                motion.marks.append(_mark("contact", t, at, f"{key[0]} touches {key[1]} at t = {t:.2f} s"))

    def _side_of(self, link: str) -> str | None:
        return next((s for s, a in self.spec.arms.items() if link in a.hand_links), None)

    def _object_pose(self, name: str) -> Pose:
        a = self.pm.object_qpos[name]
        x, y, z, w, qx, qy, qz = self.data.qpos[a : a + 7]
        q = np.array([qx, qy, qz, w]) / np.linalg.norm([qx, qy, qz, w])
        return Pose((float(x), float(y), float(z)), tuple(float(v) for v in (q if q[3] >= 0 else -q)))  # type: ignore[arg-type]

    def _as_believed(self, name: str, believed: pin.SE3) -> Pose:
        """The object's measured pose in the frame, among those its symmetries give, nearest the
        world's ``believed`` one: a hand-over relabels the frame by the face the receiver took
        (executor/coupled.py), which MuJoCo's body does not know -- a later place keeps it upright."""
        measured = self._object_pose(name).to_se3()
        if _angle(measured.rotation, believed.rotation) < math.pi / 4:
            return Pose.from_se3(measured)
        turned = [measured * S for S in self.scene.object(name).type.symmetries()]
        return Pose.from_se3(min(turned, key=lambda T: _angle(T.rotation, believed.rotation)))

    def _grasp_now(self, side: str, name: str) -> pin.SE3:
        return self.kin.tcp_pose(self._measured_q(), side).inverse() * self._object_pose(name).to_se3()

    def _dropped(self, t: float) -> tuple[str, tuple] | None:
        """A held object that left its hand: (the message, where it is)."""
        for side, name in self._holding.items():
            ref = self.grasped.get((side, name))
            if ref is None:
                continue
            off = float(np.linalg.norm(self._grasp_now(side, name).translation - ref.to_se3().translation))
            if off > DROP_M:
                p = self._object_pose(name).position
                return (f"{name} dropped from the {side} hand at t = {t:.2f} s: {off * 1000:.0f} mm off its grasp, "
                        f"at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f} m)"), p  # fmt: skip
        return None

    def _frame(self, t: float, q_plan) -> dict:
        q = self._measured_q()
        frame = {
            "t_s": round(t, 4),
            "q": [round(float(v), 6) for v in q],
            "objects": {n: [round(v, 6) for v in (*p.position, *p.quaternion)] for n in self.pm.objects for p in [self._object_pose(n)]},
            "held": sorted(self._holding.values()),
            "held_by": dict(sorted(self._holding.items())),
        }
        if q_plan is not None:  # the planned TCPs: the replay draws them as ghost lines
            frame["plan_tcp"] = {s: [round(float(v), 4) for v in self.kin.tcp_pose(q_plan, s).translation] for s in self.spec.arms}
        return frame

    # -- what the runner calls -------------------------------------------------------------------
    def execute(self, world: World, traj: Trajectory, allowed: tuple[tuple[str, str], ...], t0: float) -> Execution:
        idx = np.array([self.spec.joint_index(j) for j in traj.joint_names])
        off = float(np.max(np.abs(world.q[idx] - traj.start)))
        if off > START_TOLERANCE_RAD:  # planned before the motion ahead of it ran: physics moved the arm since
            return Execution(False, 0.0, problems=[f"trajectory starts {math.degrees(off):.2f} deg away from where physics measured the robot"])
        trial = world.fork()
        trial.q[idx] = traj.start  # the plan, in our own model, from where it was planned
        # ... with the contacts the measured world starts in (a motion planned ahead of the one
        # before it knew only the predicted world's)
        ex = self.check.execute(trial, traj, tuple(dict.fromkeys(allowed + world.contact_allowances())), t0)
        if not ex.ok:
            return ex
        wall = time.perf_counter()
        self._ensure(world)
        self._begin(world, allowed)
        q_plan = world.q.copy()
        q_plan[idx] = traj.start
        offset = self.cmd - self._command(q_plan, world)  # blended away over the motion: no jump
        offset[[i for ix in self.hands.values() for i in ix]] = 0.0
        n = max(1, math.ceil(traj.duration / TIMESTEP_S - 1e-9))

        v, a = np.zeros(self.spec.nq), np.zeros(self.spec.nq)

        held = {"dynamics": np.zeros(self.spec.nq)}  # the compensation, evaluated every SAMPLE_TICKS (it changes slowly)

        opening = self._opening_times(world, traj, idx)
        shut = {s: self.cmd[self.hands[s]].copy() for s in opening}
        wide = {s: self.spec.open_hand(s) for s in opening}

        def plan(i: int):
            q = world.q.copy()
            t = min(i * TIMESTEP_S, traj.duration)
            q[idx], v[idx], a[idx] = _sample(traj, t)
            for s, t_open in opening.items():  # an empty hand opens in the air
                share = float(np.clip((t - t_open) / HAND_MOVE_S, 0.0, 1.0))
                self.cmd[self.hands[s]] = shut[s] + share * (wide[s] - shut[s])
            vc = self.spec.apply_couplings(v)
            if self.compensate and i % SAMPLE_TICKS == 1:
                held["dynamics"] = self._compensation(q, world, vc, self.spec.apply_couplings(a))
            return q, self._command(q, world, vc, compensation=held["dynamics"]) + (1.0 - i / n) * offset

        motion, frames = _Motion(), [] if self.record else None
        before = {name: self._object_pose(name) for name in self.pm.objects if name not in self._holding.values()}
        dropped = self._run(n, motion, plan, t0, frames) or self._settle(motion, t0, frames)
        out = Execution(not dropped, motion.physical_s, frames=frames or [], chain_error=ex.chain_error)
        if dropped:
            out.problems.append(dropped)
        out.physics = self._summary(motion, before, t0)
        out.physics["sag_split"] = self._sag_split(world, traj, idx)
        if not self.compensate:
            self.believed = world.q.copy()
            self.believed[idx] = traj.end
        self._measure(world)
        self.wall_s += time.perf_counter() - wall
        self.physical_s += motion.physical_s
        return out

    def effect(self, world: World, before_q: np.ndarray, act, t0: float) -> Execution | None:
        """After an effect on ``world`` (a grab, place, open, close, a hand-over's transfer):
        the hands follow in physics. A hand that lets go opens; one that takes an object opens,
        then closes each finger until it touches the object and squeezes (``_close_on``); any
        other hand whose shape changed goes to it. In a hand-over the receiver closes first, the
        giver lets go after (at once, the object would fall between them)."""
        wall = time.perf_counter()
        self._ensure(world)
        op = getattr(act, "op", None)
        now = {s: a.object for s, a in world.state.attachments.items()}
        taken = {s: o for s, o in now.items() if self.held.get(s) != o}
        let_go = [s for s in self.held if s not in now]
        reshaped = [s for s, ix in self.hands.items() if s not in taken and s not in let_go and np.max(np.abs(world.q[ix] - before_q[ix])) > 1e-9]
        self._begin(world, tuple((o, s) for s, o in {**world.released, **taken}.items()))
        self._holding = {s: o for s, o in now.items() if s not in taken}  # a new grasp is not held yet
        placing = op is not None and op.kind in (OpKind.PLACE, OpKind.PLACE_BOTH)
        handing = bool(taken) and bool(let_go)  # a hand-over: the receiver closes first, then the giver lets go
        goal = {s: self._hand_shapes(s)[0] for s in taken} | {s: world.q[self.hands[s]] for s in reshaped}
        involved = {op.object} if op is not None and op.object else set(taken.values())
        before = {n: self._object_pose(n) for n in self.pm.objects if not world.state.holders_of(n) and n not in involved}
        # an open opens the hand; a place or a hand-over stops squeezing and backs its fingers off the
        # object a little (opened beside the objects placed before, or the other hand, they could touch
        # them): the hand opens in the air, on its way out (execute)
        release = {s: self._loosened(s) if placing or handing else self._hand_shapes(s)[0] for s in let_go}
        motion, frames = _Motion(), [] if self.record else None
        problems = []
        if not handing:
            self._relax(let_go, motion, t0, frames)
            goal |= release
        dropped = self._move_hands(goal, motion, t0, frames)
        if dropped:
            problems.append(dropped)
        if taken:
            missed = self._close_on(taken, motion, t0, frames)
            if self.grasp == "weld":  # the ablation: held whatever the fingers do
                for s, name in taken.items():
                    self._weld(s, name, True)
            else:
                problems += missed
        if handing:
            self._relax(let_go, motion, t0, frames)
            dropped = self._move_hands(release, motion, t0, frames)
            if dropped:
                problems.append(dropped)
        dropped = self._hold(motion, t0, frames)
        if dropped:
            problems.append(dropped)
        for s, name in taken.items():
            self.grasped[(s, name)] = Pose.from_se3(self._grasp_now(s, name))
            self._slip_marked.discard((s, name))
            self.targets.pop(name, None)  # taken again: where it was put no longer counts
        self.held = now
        self._holding = dict(now)
        if placing and op.object:
            self.targets[op.object] = target_pose(op, self.scene, world.state)
        out = Execution(not problems, motion.physical_s, problems=problems, frames=frames or [])
        out.physics = self._summary(motion, before, t0)
        self._measure(world)
        self.wall_s += time.perf_counter() - wall
        self.physical_s += motion.physical_s
        return out

    def _relax(self, sides: list[str], motion: _Motion, t0: float, frames) -> None:
        """The hands of ``sides`` stop squeezing (and a weld goes), the fingers staying where they
        are: they open after that, with no drag on the object."""
        for s in sides:
            self._weld(s, self.held[s], False)
        if sides:
            self._move_hands({s: self.data.qpos[self.pm.qpos[self.hands[s]]].copy() for s in sides}, motion, t0, frames, RELAX_S)

    def _weld(self, side: str, name: str, on: bool) -> None:
        """The ideal-grasp ablation: weld ``name`` to the hand of ``side`` where it is now (on)
        or let the weld go (off); nothing with friction grasps."""
        k = self.pm.welds.get((side, name)) if self.pm is not None else None
        if k is None:
            return
        m, d = self.pm.model, self.data
        if on:
            b1, b2 = m.eq_obj1id[k], m.eq_obj2id[k]
            R1 = d.xmat[b1].reshape(3, 3)
            inv, rel = np.zeros(4), np.zeros(4)
            mujoco.mju_negQuat(inv, d.xquat[b1])
            mujoco.mju_mulQuat(rel, inv, d.xquat[b2])
            m.eq_data[k, 0:3] = 0.0
            m.eq_data[k, 3:6] = R1.T @ (d.xpos[b2] - d.xpos[b1])  # the object in the hand body's frame, as it is
            m.eq_data[k, 6:10] = rel
            m.eq_data[k, 10] = 1.0  # torquescale
        d.eq_active[k] = 1 if on else 0

    def _loosened(self, side: str) -> np.ndarray:
        """The hand's fingers backed off from where they hold by twice their squeeze, at least
        LOOSEN_RAD (LOOSEN_M for a sliding finger): off the object, still beside it."""
        idx = self.hands[side]
        open_, closed = self._hand_shapes(side)
        direction = np.sign(closed - open_)
        least = np.where(self.sliding[idx], LOOSEN_M, LOOSEN_RAD)
        back = np.where(direction != 0, np.maximum(2.0 * self.spec.physics.squeeze[idx], least), 0.0)
        q = self.data.qpos[self.pm.qpos[idx]]
        return np.where(direction > 0, np.maximum(q - back, np.minimum(open_, q)), np.minimum(q + back, np.maximum(open_, q)))

    def _sag_split(self, world: World, traj: Trajectory, idx: np.ndarray) -> dict[str, dict[str, float]]:
        """A motion of both arms (thesis 6.3.3/6.4): per arm, the largest TCP sag the model
        predicts uncompensated over the motion, split into the arm's own -- the other arm held
        where it started, as an arm planned alone knows it -- and what the other arm's motion
        adds through the torso [mm]. Empty for a motion of one arm."""
        moving = [s for s in self.spec.arms if set(self.spec.group(self.spec.arm(s).group)) <= set(traj.joint_names)]
        if len(moving) < 2:
            return {}
        payloads = self._payloads(world)
        q = world.q.copy()
        q[idx] = traj.start
        start = q.copy()
        out = {s: {"own_mm": 0.0, "other_mm": 0.0, "total_mm": 0.0} for s in moving}
        for k in range(0, len(traj.times), max(1, round(0.05 / traj.dt))):
            q[idx] = traj.positions[k]
            total = self.compliance.tcp_sag(q, payloads)
            for s in moving:
                alone = q.copy()
                other = self.spec.indices(self.spec.arm(next(o for o in moving if o != s)).group)
                alone[other] = start[other]
                own = self.compliance.tcp_sag(alone, payloads)[s]
                e = out[s]
                e["own_mm"] = max(e["own_mm"], 1000 * float(np.linalg.norm(own)))
                e["other_mm"] = max(e["other_mm"], 1000 * float(np.linalg.norm(total[s] - own)))
                e["total_mm"] = max(e["total_mm"], 1000 * float(np.linalg.norm(total[s])))
        return {s: {k: round(v, 2) for k, v in e.items()} for s, e in out.items()}

    def _opening_times(self, world: World, traj: Trajectory, idx: np.ndarray) -> dict[str, float]:
        """Per empty hand that is not open: when in ``traj`` its TCP is OPEN_AFTER_M from where it
        starts (it opens then, in the air, after leaving what it let go of); a motion that never
        gets that far opens nothing."""
        out = {}
        q = world.q.copy()
        for side in self.spec.arms:
            if side in world.state.attachments or np.max(np.abs(self.cmd[self.hands[side]] - self._hand_shapes(side)[0])) < 1e-3:
                continue
            if not set(self.spec.group(self.spec.arm(side).group)) & set(traj.joint_names):
                continue
            p0 = self.kin.tcp_pose(world.q, side).translation
            for k in range(0, len(traj.times), 5):
                q[idx] = traj.positions[k]
                if np.linalg.norm(self.kin.tcp_pose(q, side).translation - p0) >= OPEN_AFTER_M:
                    out[side] = float(traj.times[k])
                    break
        return out

    def _hold(self, motion: _Motion, t0: float, frames) -> str | None:
        """Hold the commands until the fingers and what they hold are still (at least
        HAND_HOLD_S, at most SETTLE_MAX_S): a grasp settles before the hand is measured."""
        d = self.data
        fingers = self.pm.dof[[i for ix in self.hands.values() for i in ix]]
        ticks = int(HAND_HOLD_S / TIMESTEP_S)
        dropped = self._run(ticks, motion, None, t0 + motion.physical_s, frames)
        for _ in range(int((SETTLE_MAX_S - HAND_HOLD_S) / (SAMPLE_TICKS * TIMESTEP_S))):
            if dropped or np.max(np.abs(d.qvel[fingers])) < SETTLE_SPEED:
                break
            dropped = self._run(SAMPLE_TICKS, motion, None, t0 + motion.physical_s, frames)
        return dropped

    def _move_hands(self, goal: dict[str, np.ndarray], motion: _Motion, t0: float, frames, duration: float = HAND_MOVE_S) -> str | None:
        """The hands' commands from where they are to ``goal`` (side -> hand joints) in ``duration``."""
        if not goal:
            return None
        start = {s: self.cmd[self.hands[s]].copy() for s in goal}
        ticks = int(duration / TIMESTEP_S)

        def plan(i: int):
            cmd = self.cmd.copy()
            for s, g in goal.items():
                cmd[self.hands[s]] = start[s] + min(1.0, i / ticks) * (g - start[s])
            return None, cmd

        return self._run(ticks, motion, plan, t0 + motion.physical_s, frames)

    def _close_on(self, taken: dict[str, str], motion: _Motion, t0: float, frames) -> list[str]:
        """Each hand of ``taken`` closes on its object: every finger joint moves towards the
        hand's ``closed`` configuration at its speed limit until a body it moves touches the
        object, then is commanded ``squeeze`` past where it stopped; a hand whose fingers
        touch the object with fewer than two bodies holds nothing (one problem each)."""
        phys = self.spec.physics
        active = {s: np.ones(len(self.hands[s]), dtype=bool) for s in taken}
        closed = {s: self._hand_shapes(s)[1] for s in taken}
        for _ in range(int(CLOSE_MAX_S / (SAMPLE_TICKS * TIMESTEP_S))):
            for s, name in taken.items():
                idx = self.hands[s]
                touching = self._touching(s, name)
                q = self.data.qpos[self.pm.qpos[idx]]
                for k, j in enumerate(idx):
                    if not active[s][k]:
                        continue
                    direction = np.sign(closed[s][k] - self.cmd[j])
                    if touching & self.moved_by[j]:  # this joint's finger is on the object: squeeze
                        active[s][k] = False
                        self.cmd[j] = q[k] + np.sign(closed[s][k] - self._hand_shapes(s)[0][k]) * phys.squeeze[j]
                    elif direction == 0:
                        active[s][k] = False
                    else:
                        step = self.spec.velocity[j] * SAMPLE_TICKS * TIMESTEP_S
                        self.cmd[j] = closed[s][k] if abs(closed[s][k] - self.cmd[j]) <= step else self.cmd[j] + direction * step
            if not any(a.any() for a in active.values()):
                break
            self.data.ctrl[self.pm.actuator] = self.cmd
            self._run(SAMPLE_TICKS, motion, None, t0 + motion.physical_s, frames)
        problems = []
        for s, name in taken.items():
            touching = self._touching(s, name)
            if len(touching) < 2 or not self._opposed(s, name):
                on = f" (only {', '.join(sorted(touching))}, from one side)" if touching else ""
                problems.append(f"the {s} hand closed on {name} but its fingers do not touch it from opposite sides{on}: it holds nothing")
        return problems

    def _opposed(self, side: str, name: str) -> bool:
        """Whether the hand's contacts with the object press from opposite sides (two contact
        normals more than 120 deg apart): fingers on one face alone hold nothing."""
        pm, d = self.pm, self.data
        links = set(self.spec.arm(side).hand_links)
        normals = []
        for c in d.contact[: d.ncon]:
            a, b = pm.owner[c.geom1], pm.owner[c.geom2]
            if c.dist > 0:
                continue
            if a == ("object", name) and b[0] == "robot" and b[1] in links:
                normals.append(np.array(c.frame[:3]))
            elif b == ("object", name) and a[0] == "robot" and a[1] in links:
                normals.append(-np.array(c.frame[:3]))
        return any(float(u @ v) < OPPOSED_COS for i, u in enumerate(normals) for v in normals[i + 1 :])

    def hold(self, world: World, seconds: float, t0: float = 0.0) -> Execution:
        """Let physics run ``seconds`` with every command held (the robot standing, the hands
        as they are); the world is measured after. How far held objects slipped in that time,
        what dropped."""
        self._ensure(world)
        self._begin(world, world.contact_allowances())
        motion = _Motion()
        before = {n: self._object_pose(n) for n in self.pm.objects if not world.state.holders_of(n)}
        grasps = {o: self._grasp_now(s, o).translation for s, o in self._holding.items()}
        dropped = self._run(round(seconds / TIMESTEP_S), motion, None, t0)
        out = Execution(not dropped, motion.physical_s, problems=[dropped] if dropped else [])
        out.physics = self._summary(motion, before, t0)
        out.physics["slip_mm"] = {o: round(1000 * float(np.linalg.norm(self._grasp_now(s, o).translation - grasps[o])), 3)
                                  for s, o in self._holding.items()}  # fmt: skip  # while held, not since the grasp
        self._measure(world)
        self.physical_s += motion.physical_s
        return out

    def finish(self, world: World) -> dict | None:
        """The run's physics: each placed object's final error against its target, times."""
        if self.pm is None:
            return None
        placements = {}
        for name, target in sorted(self.targets.items()):
            e_m, e_rad = placement_error(self.scene, name, self._object_pose(name), target)
            placements[name] = {"error_mm": round(e_m * 1000, 2), "error_deg": round(math.degrees(e_rad), 2)}
        return {
            "compensate": self.compensate,
            "grasp": self.grasp,
            "placements": placements,
            "physical_s": round(self.physical_s, 3),
            "wall_s": round(self.wall_s, 3),
            "realtime_factor": round(self.physical_s / self.wall_s, 2) if self.wall_s else None,
        }

    # -- bookkeeping -----------------------------------------------------------------------------
    def _begin(self, world: World, allowed) -> None:
        """What the hands hold and may touch during the next motion."""
        self._holding = {s: a.object for s, a in world.state.attachments.items()}
        touch: dict[str | None, set[str]] = {}
        for obj, side in allowed:
            touch.setdefault(side, set()).add(obj)
        for side, obj in self._holding.items():
            touch.setdefault(side, set()).add(obj)
        self._touchable = touch
        for side, obj in list(self.grasped):
            if self._holding.get(side) != obj:
                del self.grasped[(side, obj)]

    def _touching(self, side: str, name: str) -> set[str]:
        pm, d = self.pm, self.data
        links = set(self.spec.arm(side).hand_links)
        out = set()
        for c in d.contact[: d.ncon]:
            a, b = pm.owner[c.geom1], pm.owner[c.geom2]
            for x, y in ((a, b), (b, a)):
                if x[0] == "robot" and x[1] in links and y == ("object", name) and c.dist <= 0:
                    out.add(x[1])
        return out

    def _measure(self, world: World) -> None:
        """The world as physics has it: objects, each held object's grasp now, the joints --
        measured where the run compensates; without compensation the arms as the plan left
        them (the thesis' robot: its planner knew the commanded joints, not how far they sag),
        a held object's grasp then relative to that belief."""
        measured = self._measured_q()
        if self.compensate or self.believed is None:
            world.q[:] = measured
        else:
            world.q[:] = self.believed
            hands = [i for ix in self.hands.values() for i in ix]
            world.q[hands] = measured[hands]
        believed = {s: self.kin.tcp_pose(world.q, s) * att.tcp_T_object.to_se3() for s, att in world.state.attachments.items()}
        for name in self.pm.objects:
            holders = world.state.holders_of(name)
            if not holders:
                world.state.objects[name] = self._as_believed(name, world.state.objects[name].to_se3())
        for side, att in list(world.state.attachments.items()):
            if len(world.state.holders_of(att.object)) == 1:
                grasp = self.kin.tcp_pose(world.q, side).inverse() * self._as_believed(att.object, believed[side]).to_se3()
                world.state.attachments[side] = type(att)(att.object, side, Pose.from_se3(grasp))
        world.touching = self._padded_touches(world)

    def _padded_touches(self, world: World) -> dict[str, tuple[str, ...]]:
        """Per hand: the objects it neither holds nor let go of that it touches in our padded
        collision model as measured (physics puts a finger where the plan did not): the next
        motion may start there, and leaves on a straight piece (planners/approach.py)."""
        if self._padded is None:
            self._padded = CollisionChecker(self.spec, self.scene, world.state, wall=False)
        self._padded.retarget(world.state, tuple((o, s) for s, o in world.released.items()))  # not the touches themselves
        out: dict[str, set[str]] = {}
        for c in self._padded.contacts(world.q):
            a, b = (c.a, c.b) if not c.a.startswith(("object:", "obstacle:")) else (c.b, c.a)
            side = self._side_of(a)
            if side is not None and b.startswith("object:") and world.released.get(side) != b.removeprefix("object:"):
                out.setdefault(side, set()).add(b.removeprefix("object:"))
        return {s: tuple(sorted(v)) for s, v in out.items()}

    def _summary(self, motion: _Motion, before: dict[str, Pose], t0: float) -> dict:
        """A motion's or hand action's physics (started at ``t0``), its marks with it."""
        t_end = t0 + motion.physical_s
        tcp = {s: {"max_mm": round(max(v) * 1000, 2), "rms_mm": round(math.sqrt(float(np.mean(np.square(v)))) * 1000, 2)}
               for s, v in motion.tcp.items() if v}  # fmt: skip
        slip = {}
        for side, name in self._holding.items():  # a two-handed object: its larger slip
            ref = self.grasped.get((side, name))
            if ref is not None:
                off = float(np.linalg.norm(self._grasp_now(side, name).translation - ref.to_se3().translation))
                slip[name] = max(round(off * 1000, 2), slip.get(name, 0.0))
                if off > SLIP_MARK_M and (side, name) not in self._slip_marked:  # once per grasp, when it first goes past
                    self._slip_marked.add((side, name))
                    motion.marks.append(_mark("slip", t_end, self._object_pose(name).position, f"{name} slipped {off * 1000:.1f} mm in the {side} hand by t = {t_end:.2f} s"))
        pushed = []
        for name, pose in before.items():
            now = self._object_pose(name)
            moved = float(np.linalg.norm(np.subtract(now.position, pose.position)))
            turned = float(np.linalg.norm(pin.log3(pose.to_se3().rotation.T @ now.to_se3().rotation)))
            if moved > PUSH_M or turned > PUSH_RAD:
                by = sorted({link for (link, obj), _ in motion.touches.items() if obj == name})
                pushed.append({"object": name, "moved_mm": round(moved * 1000, 1), "turned_deg": round(math.degrees(turned), 1), "by": by})
                motion.marks.append(_mark("push", t_end, now.position, f"{name} pushed {moved * 1000:.0f} mm, turned {math.degrees(turned):.0f} deg"
                                          + (f" by {', '.join(by)}" if by else "")))  # fmt: skip
        contacts = [{"t_s": t, "link": link, "other": other} for (link, other), t in sorted(motion.contacts.items(), key=lambda kv: kv[1])]
        return {"tcp_error": tcp, "slip_mm": slip, "contacts": contacts, "pushed": pushed, "physical_s": round(motion.physical_s, 3),
                "marks": sorted(motion.marks, key=lambda m: m["t_s"])}  # fmt: skip


def _angle(A: np.ndarray, B: np.ndarray) -> float:
    """The rotation angle between two rotation matrices [rad]."""
    return math.acos(max(-1.0, min(1.0, (float(np.trace(A.T @ B)) - 1.0) / 2.0)))


def _mark(kind: str, t: float, at, text: str) -> dict:
    return {"kind": kind, "t_s": round(float(t), 3), "at": [round(float(v), 4) for v in at], "text": text}


def _sample(traj: Trajectory, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, velocities and accelerations at ``t`` (linear between samples)."""
    k = int(np.clip(np.searchsorted(traj.times, t, side="right") - 1, 0, len(traj.times) - 2)) if len(traj.times) > 1 else 0
    if len(traj.times) == 1:
        return traj.positions[0], traj.velocities[0], traj.accelerations[0]
    w = float(np.clip((t - traj.times[k]) / (traj.times[k + 1] - traj.times[k]), 0.0, 1.0))
    return tuple((1 - w) * x[k] + w * x[k + 1] for x in (traj.positions, traj.velocities, traj.accelerations))  # type: ignore[return-value]


def placement_error(scene: Scene, name: str, pose: Pose, target: Pose) -> tuple[float, float]:
    """Distance [m] between the object's geometry centre and its target's, and the smallest
    rotation [rad] between them over the object's symmetries (a cube turned by 90 deg is placed)
    and the turns about the vertical a place may choose (``PLACE_YAW_STEP_DEG``: the planner
    picks the one its arm reaches best; robots/grasping.py place_poses)."""
    t = scene.object(name).type
    A, B = object_placement(t, pose), object_placement(t, target)
    turns = [pin.utils.rotate("z", math.radians(k * PLACE_YAW_STEP_DEG)) for k in range(round(360 / PLACE_YAW_STEP_DEG))]
    angle = min(float(np.linalg.norm(pin.log3((Z @ B.rotation).T @ A.rotation @ S.rotation))) for S in t.symmetries() for Z in turns)
    return float(np.linalg.norm(A.translation - B.translation)), angle

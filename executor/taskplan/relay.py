"""Objects that must change sides (issue 23.2): both arms take them in turn.

An object that stands on one arm's side (outside the shared band) and whose every target lies
on the other's can go three ways:

* **crossing** -- one arm reaches both and carries it across alone: an ordinary job of the
  model (its steps are never parallel: the arm passes through the shared band);
* **hand-over** -- the giver grasps it, the two hands meet in front of the robot (the
  hand-over search of executor/coupled.py, the very one the run will do), the receiver takes
  it and puts it at the target;
* **put-down** -- the giver puts it down at a spot on a support both reach, leaves the band
  while the receiver grasps it there, and the receiver puts it at the target.

Each is costed from its own goal configurations with the timing's rest-to-rest bound (x the
robot's ``motion_over_bound``), as the model's jobs are; the solver chooses among them
(``plan-task --relay`` forces one, which is how ``bench plan-task --relays`` runs the
alternatives side by side).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from executor.taskplan.goal import Target
from executor.world import World
from robots.world import Attachment, Pose

KINDS = ("handover", "put-down")
RELAY_CHOICES = ("auto", "crossing", *KINDS)  # plan-task --relay
SPOT_STEP_M = 0.08  # put-down spots: a grid of this step on the supports, across the middle ...
SPOT_ROWS = (0.0, 0.06, -0.06)  # ... at these y [m] (the shared band)
SPOT_CLEAR_M = 0.12  # ... at least this far from every object's start and every target of the goal
SPOTS_TRIED = 6  # the nearest candidates tried, in order of the detour through them


@dataclass
class Parts:
    """The model's parts a relay is costed with."""

    spec: object
    scene: object
    goal: object
    kin: object
    ik: dict
    checks: object  # executor.predict.CheckerCache
    q0: np.ndarray
    ref: dict[str, np.ndarray]  # where each arm comes from (whole joint vectors)
    move_s: Callable  # move_s(side, from, to): one straight arm motion [s]
    grasps: dict  # (object, arm) -> the model's grasp: (whole joint vector, the object in the TCP frame) or None
    _planner: list = field(default_factory=list)

    def coupled(self):
        """The hand-over search (executor/coupled.py), built once."""
        if not self._planner:
            from executor.coupled import CoupledPlanner

            self._planner.append(CoupledPlanner(self.spec, self.scene, self.checks))
        return self._planner[0]


@dataclass
class Relay:
    """One object taken to one target by both arms in turn: ``how`` is handover or put-down."""

    obj: str
    how: str
    giver: str
    receiver: str
    target: Target
    q_grasp: np.ndarray  # the giver's arm at the grasp
    q_give: np.ndarray  # ... where it lets go (the meeting; the put-down at the spot)
    q_back: np.ndarray  # ... once it has let go (hand-over: backed off; put-down: home, out of the band)
    q_take: np.ndarray  # the receiver's arm where it takes the object
    q_place: np.ndarray  # ... at the target
    spot: Pose | None  # put-down: where the object waits
    back_y: float  # the giver's TCP y once it has let go, the receiver's at the target [m]
    place_y: float
    duration_s: float = 0.0  # the model's sequence-free estimate (from the arms' reference configurations)
    giver_s: float = 0.0  # ... of which each arm moves (the lower bound counts these)
    receiver_s: float = 0.0
    others: dict[str, float] = field(default_factory=dict)  # the other ways for this object and target: their estimates
    forced: bool = False  # plan-task --relay: the only way the model was given

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.obj, f"{self.how} {self.giver} to {self.receiver}", self.target.label)

    @property
    def arm(self) -> str:  # the arm that starts it
        return self.giver

    def steps_s(self, move_s, at: dict[str, np.ndarray]) -> tuple[float, float]:
        """(the giver's grab, the rest) from where the arms stand (``at``), with ``move_s(side, from, to)``."""
        g, r = self.giver, self.receiver
        grab = move_s(g, at[g], self.q_grasp)
        carry = move_s(g, self.q_grasp, self.q_give)
        take = move_s(r, at[r], self.q_take)
        if self.how == "handover":  # both arms to the meeting in one joint motion, the giver backs off
            rest = max(carry, take) + move_s(g, self.q_give, self.q_back)
        else:  # put down, then the receiver comes while the giver goes home (one move_both)
            rest = carry + max(take, move_s(g, self.q_give, self.q_back))
        return grab, rest + move_s(r, self.q_take, self.q_place)


def sides(regions, scene, obj: str, targets: list[Target]) -> tuple[str, list[Target]] | None:
    """(the giver, the targets on the other arm's side) for an object standing on one arm's side;
    None where it stands in the shared band or no target lies across."""
    o = scene.object(obj)
    radius = o.type.footprint_radius
    y = o.pose.position[1]
    giver = next((s for s in ("left", "right") if regions.disjoint(s, y, 0.0)), None)
    if giver is None:
        return None
    receiver = "right" if giver == "left" else "left"
    across = [t for t in targets if regions.disjoint(receiver, t.pose.position[1], radius)]
    return (giver, across) if across else None


def spots(goal, obj: str, targets: list[Target]) -> list[Pose]:
    """Put-down spots across the middle, on the supports, clear of the goal's objects and
    targets, in order of the detour from the object to its targets through them."""
    scene = goal.scene
    o = scene.object(obj)
    radius = o.type.footprint_radius
    busy = [np.array(ob.pose.position[:2]) for ob in scene.objects.values()] + [np.array(t.pose.position[:2]) for t in goal.all_targets()]
    start = np.array(o.pose.position[:2])
    end = np.mean([np.array(t.pose.position[:2]) for t in targets], axis=0)
    out = []
    for sup in scene.supports:
        reach = math.hypot(sup.size[0], sup.size[1]) / 2 if sup.shape == "box" else sup.size[0]  # contains_xy decides
        x0, x1 = sup.pose.position[0] - reach, sup.pose.position[0] + reach
        for x in np.arange(math.ceil(x0 / SPOT_STEP_M) * SPOT_STEP_M, x1, SPOT_STEP_M):
            for y in SPOT_ROWS:
                p = np.array([x, y])
                if not sup.contains_xy(float(x), y, radius) or any(np.linalg.norm(p - b) < SPOT_CLEAR_M for b in busy):
                    continue
                detour = float(np.linalg.norm(p - start) + np.linalg.norm(end - p))
                out.append((detour, Pose.from_xyz_yaw(round(float(x), 3), y, sup.top_z())))
    return [p for _, p in sorted(out, key=lambda t: (t[0], t[1].position))]


def relays(ctx: Parts, obj: str, giver: str, targets: list[Target], kinds) -> list[Relay]:
    """Every relay of ``obj`` from ``giver`` to ``targets`` the model finds feasible."""
    from executor.taskplan.model import _place

    spec, scene = ctx.spec, ctx.scene
    receiver = "right" if giver == "left" else "left"
    gidx, ridx = spec.indices(spec.arm(giver).group), spec.indices(spec.arm(receiver).group)
    grasp = ctx.grasps.get((obj, giver))
    if grasp is None:
        return []
    q_full, X = grasp[0].copy(), grasp[1]
    q_full[ridx] = ctx.ref[receiver][ridx]
    ref = {s: ctx.ref[s][spec.indices(spec.arm(s).group)] for s in spec.arms}  # the model's sequence-free start of each arm
    out = []
    for how in kinds:
        took = _handover(ctx, obj, giver, receiver, q_full, X) if how == "handover" else _put_down(ctx, obj, giver, receiver, q_full, X, targets)
        if took is None:
            continue
        q_give, q_back, q_take, w_taken, X_r, spot = took
        for t in targets:
            q_place = _place(spec, scene, ctx.ik, ctx.checks, w_taken, obj, receiver, X_r, t)
            if q_place is None:
                continue
            qp = w_taken.copy()
            qp[ridx] = q_place
            qb = q_full.copy()
            qb[gidx] = q_back
            r = Relay(obj, how, giver, receiver, t, q_full[gidx].copy(), q_give, q_back, q_take, q_place, spot,
                      float(ctx.kin.tcp_pose(qb, giver).translation[1]), float(ctx.kin.tcp_pose(qp, receiver).translation[1]))  # fmt: skip
            grab, rest = r.steps_s(ctx.move_s, ref)
            r.duration_s = grab + rest
            r.giver_s = grab + ctx.move_s(giver, r.q_grasp, q_give) + (ctx.move_s(giver, q_give, q_back) if how == "put-down" else 0.0)
            r.receiver_s = ctx.move_s(receiver, ref[receiver], q_take) + ctx.move_s(receiver, q_take, q_place)
            out.append(r)
    return out


def _handover(ctx: Parts, obj: str, giver: str, receiver: str, q_full: np.ndarray, X):
    """The meeting the run's hand-over search finds from the giver's grasp: (q_give, q_back,
    q_take, the whole joint vector once the receiver holds it, its grasp, None) or None."""
    from executor.coupled import CoupledError
    from executor.coupled import apply as apply_coupled

    spec = ctx.spec
    w = World(spec, ctx.scene, q_full)
    w.state.attachments[giver] = Attachment(obj, giver, X)
    try:
        c = ctx.coupled().handover(w, obj, giver, receiver)
    except CoupledError:
        return None
    apply_coupled(spec, ctx.scene, ctx.kin, w, c)
    return c.goal[giver], c.back_off, c.goal[receiver], w.q.copy(), w.state.attachments[receiver].tcp_T_object, None


def _put_down(ctx: Parts, obj: str, giver: str, receiver: str, q_full: np.ndarray, X, targets: list[Target]):
    """The first spot the giver can put the object down at and the receiver grasp it from:
    (q_give, q_give, q_take, the whole joint vector at the receiver's grasp, its grasp, the spot) or None."""
    from executor.taskplan.model import _grasp, _place

    spec, scene = ctx.spec, ctx.scene
    gidx = spec.indices(spec.arm(giver).group)
    for spot in spots(ctx.goal, obj, targets)[:SPOTS_TRIED]:
        q_give = _place(spec, scene, ctx.ik, ctx.checks, q_full, obj, giver, X, Target(spot, "spot"))
        if q_give is None:
            continue
        took = _grasp(spec, scene, ctx.kin, ctx.ik, ctx.checks, ctx.q0, ctx.ref[receiver], obj, receiver, at=spot)
        if took is None:
            continue
        q_take_full, X_r = took
        q_take_full[gidx] = ctx.q0[gidx]  # the giver has gone home (the script's `home` beside the receiver's grab)
        return q_give, ctx.q0[gidx].copy(), q_take_full[spec.indices(spec.arm(receiver).group)].copy(), q_take_full, X_r, spot
    return None
